//! `ipmc drive` (being written; see the issue tracker).

use std::process::ExitCode;

/// Options of `ipmc drive`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `ipmc drive`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`ipmc drive` is not available in this build yet")
}
