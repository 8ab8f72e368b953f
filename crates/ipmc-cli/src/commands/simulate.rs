//! `ipmc simulate` (being written; see the issue tracker).

use std::process::ExitCode;

/// Options of `ipmc simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `ipmc simulate`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`ipmc simulate` is not available in this build yet")
}
