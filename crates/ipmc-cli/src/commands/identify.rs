//! `ipmc identify` (being written; see the issue tracker).

use std::process::ExitCode;

/// Options of `ipmc identify`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `ipmc identify`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`ipmc identify` is not available in this build yet")
}
