//! `ipmc plan` (being written; see the issue tracker).

use std::process::ExitCode;

/// Options of `ipmc plan`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `ipmc plan`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`ipmc plan` is not available in this build yet")
}
