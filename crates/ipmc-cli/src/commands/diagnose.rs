//! `ipmc diagnose` (being written; see the issue tracker).

use std::process::ExitCode;

/// Options of `ipmc diagnose`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `ipmc diagnose`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`ipmc diagnose` is not available in this build yet")
}
