//! `ipmc identify plant`: the step experiments of ch 6.1 on the scenario's nonlinear model
//! (amplitude steps 2.5 and 3.5 V; bias steps 0.5 and 1 V at 3 V), the fits of G11, G12 and
//! G22 (eq 6.1-6.5) by simulation-error minimization, a comparison with the seed's
//! equations, and the plant file a `kind: decoupling` or `kind: mrac` controller reads.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use ipmc_control::identify::{identify_plant, run_experiment, PlantExperimentsConfig};
use rayon::prelude::*;

use crate::progress::Progress;
use crate::scenario;

/// Options of `ipmc identify plant`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  ipmc identify plant --out plant.yaml
  ipmc identify plant scenarios/vehicle-4v.yaml --duration 80 --out runs/plant.yaml

Runs five simulations in parallel (two amplitude steps, the unbiased reference and two bias
steps), averages speed and heading over each 2 Hz stroke, and fits
G11 = K/(a2 s^2 + a1 s + 1), G12 = c s/(s^2 + b1 s + b0), G22 = (n1 s + n0)/(s^2 + d1 s + d0).
Use the written file as `plant: plant.yaml` in a decoupling or MRAC controller.")]
pub struct Args {
    /// The scenario (model, solver); the embedded default vehicle when omitted.
    pub scenario: Option<PathBuf>,
    /// Write the identified plant (YAML).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Length of each experiment, s.
    #[arg(long, default_value_t = 60.0)]
    pub duration: f64,
    /// Time of the bias steps, s.
    #[arg(long, default_value_t = 20.0)]
    pub bias_step_time: f64,
    /// Override scenario fields, `key.path=value` (repeatable).
    #[arg(long = "set")]
    pub sets: Vec<String>,
}

/// Runs `ipmc identify plant`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let sc = scenario::load(args.scenario.as_deref(), &args.sets)?;
    let cfg = PlantExperimentsConfig {
        duration_s: args.duration,
        bias_step_time_s: args.bias_step_time,
        ..PlantExperimentsConfig::default()
    };
    cfg.validate("--duration/--bias-step-time")
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let experiments = cfg.experiments();
    eprintln!(
        "running {} experiments of {} s on {}",
        experiments.len(),
        cfg.duration_s,
        sc.name()
    );
    let progress = Progress::new(experiments.len() as u64, "identify plant");
    let records: Vec<_> = experiments
        .par_iter()
        .map(|e| {
            let r = run_experiment(&sc.model, &sc.file.solver, &cfg, *e);
            progress.inc(1);
            r
        })
        .collect::<Result<_, _>>()?;
    progress.finish();
    let id = identify_plant(
        &cfg,
        &records,
        &format!("identified from {} (ipmc identify plant)", sc.name()),
    )?;
    println!("{}", id.comparison_table());
    let worst = id
        .g11
        .iter()
        .chain([&id.g12, &id.g22])
        .flat_map(|e| e.fit_percent.iter().copied())
        .fold(f64::INFINITY, f64::min);
    if worst < 50.0 {
        eprintln!("warning: a fit is below 50 % ({worst:.1} %): the linear structure of ch 6.1 explains this response poorly");
    }
    if let Some(path) = &args.out {
        let mut file = id.plant.to_config();
        file.identification = Some(id.summary(&sc.source));
        let text = serde_yaml::to_string(&file).context("serializing the plant")?;
        let header = "# Linear plant y = G u of eq 6.6 (u = [A, B] in V, y = [speed m/s, heading rad]),\n# coefficients in descending powers of s. Written by `ipmc identify plant`.\n";
        std::fs::write(path, format!("{header}{text}"))
            .with_context(|| format!("cannot write `{}`", path.display()))?;
        eprintln!("wrote {}", path.display());
    } else if args.duration <= 0.0 {
        bail!("--duration must be positive");
    }
    Ok(ExitCode::SUCCESS)
}
