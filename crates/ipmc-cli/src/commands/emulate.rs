//! `ipmc emulate` (being written; see the issue tracker).

use std::process::ExitCode;

/// Options of `ipmc emulate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `ipmc emulate`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`ipmc emulate` is not available in this build yet")
}
