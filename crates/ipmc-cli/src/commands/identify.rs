//! `ipmc identify`: calibrate a strip and a vehicle from bench measurements (seed ch 3.2,
//! 4.3.2-4.3.4) with the pure fits of [`ipmc_model::identify`].
//!
//! One subcommand per experiment: `electrical` (voltage and current: R1, R2, C, tau_Q of
//! eq 2.1-2.2), `moment` (blocking force: K_u, tau_u, tau_u2 of eq 2.3/2.5 via eq 3.21),
//! `drag` (towing rig: C_dh of eq 4.14 and 4.20) and `hydro` (CFD or tunnel table: C_D, C_L
//! of eq 4.17-4.18 and C_t, C_n of eq 4.19). Each prints the constants with standard errors
//! and the fit percentage, and the YAML fragment a scenario accepts (`--out` writes it);
//! `--svg` draws the measurement against the fit.
//!
//! Adding a subcommand (for example `plant`, in its own `identify_plant.rs`) is one
//! variant of [`Command`] and one line in [`run`].

mod common;
mod drag;
mod electrical;
mod hydro;
mod moment;
#[path = "identify_plant.rs"]
mod plant;

use std::process::ExitCode;

/// Options of `ipmc identify`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  ipmc identify electrical chirp.csv --out strip.yaml --svg current.svg
  ipmc identify moment step4v.csv --length-m 0.045 --electrical strip.yaml --out strip.yaml
  ipmc identify drag towing.csv --area-m2 2.571e-3 --svg drag.svg
  ipmc identify hydro cfd-table.csv --out hydro.yaml

The printed YAML (and the --out file) has the shape of a scenario's `model:` block, so it can
be pasted into a scenario or given back with --electrical/--base. Run
`ipmc identify <experiment> --help` for the CSV columns each experiment needs.")]
pub struct Args {
    /// The experiment the data come from.
    #[command(subcommand)]
    pub command: Command,
}

/// The bench experiments.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// R1, R2, C and tau_Q (eq 2.1-2.2) from a voltage and the strip's current (t_s, voltage_v, current_a).
    Electrical(electrical::Args),
    /// K_u, tau_u and tau_u2 (eq 2.3/2.5) from the blocking force at the tip (t_s, voltage_v, force_n).
    Moment(moment::Args),
    /// The head drag coefficient C_dh(V) (eq 4.14, 4.20) from a towing rig (speed_mps, force_n).
    Drag(drag::Args),
    /// The fin's C_D, C_L polynomials (eq 4.17-4.18) and C_t, C_n (eq 4.19) from a table (angle_rad, cd, cl).
    Hydro(hydro::Args),
    /// The linear plant G(s) of ch 6.1 (G11, G12, G22) from step experiments on the model.
    Plant(plant::Args),
}

/// Runs `ipmc identify`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.command {
        Command::Electrical(a) => electrical::run(a),
        Command::Moment(a) => moment::run(a),
        Command::Drag(a) => drag::run(a),
        Command::Hydro(a) => hydro::run(a),
        Command::Plant(a) => plant::run(a),
    }
}
