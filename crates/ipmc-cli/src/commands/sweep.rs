//! `ipmc sweep` (being written; see the issue tracker).

use std::process::ExitCode;

/// Options of `ipmc sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `ipmc sweep`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`ipmc sweep` is not available in this build yet")
}
