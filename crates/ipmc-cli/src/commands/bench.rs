//! `ipmc bench`: the simulator's speed benchmark. Runs the embedded default scenario (the
//! Table 4.1-4.3 vehicle, 4 V, 2 Hz, 60 s) for n = 2, 3, 4 elements on one thread and
//! reports the real-time factor and the cost growth with n, measured in one run so the
//! ratios are comparable on a noisy machine.

use std::process::ExitCode;
use std::sync::Arc;

use ipmc_model::sim;

use crate::scenario;

/// Options of `ipmc bench`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  cargo run --release -p ipmc-cli -- bench
  ipmc bench --rtol 1e-4 --elements 2,3,4,5 --repeat 3")]
pub struct Args {
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = 1e-6)]
    pub rtol: f64,
    /// Element counts to run, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![2usize, 3, 4])]
    pub elements: Vec<usize>,
    /// Runs per element count; the fastest is reported (the machine is shared and noisy).
    #[arg(long, default_value_t = 2)]
    pub repeat: usize,
    /// Simulated duration, s.
    #[arg(long, default_value_t = 60.0)]
    pub duration: f64,
}

/// Runs `ipmc bench`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.repeat == 0 || args.elements.is_empty() {
        anyhow::bail!("--repeat must be at least 1 and --elements must name at least one count");
    }
    if cfg!(debug_assertions) {
        eprintln!("note: this is a debug build; run `cargo run --release -p ipmc-cli -- bench` for numbers worth reporting");
    }
    let base = scenario::load(None, &[])?;
    println!(
        "ipmc bench: {} for {:.0} s at rtol {:e}, best of {} runs, one thread",
        base.name(),
        args.duration,
        args.rtol,
        args.repeat
    );
    println!(
        "{:>3} {:>10} {:>10} {:>12} {:>10} {:>9}",
        "n", "wall_s", "rtf", "steps", "rhs_evals", "vs_first"
    );
    let mut first: Option<f64> = None;
    for &n in &args.elements {
        let mut cfg = base.model.clone();
        cfg.elements = n;
        let mut solver = base.file.solver.clone();
        solver.rtol = args.rtol;
        let mut best: Option<sim::Run> = None;
        for _ in 0..args.repeat {
            let r = sim::run(
                &cfg,
                vec![],
                &solver,
                Arc::new(base.file.input.clone()),
                args.duration,
                base.file.output.sample_rate_hz,
                &mut |_| {},
            )?;
            if best.as_ref().map(|b| r.wall < b.wall).unwrap_or(true) {
                best = Some(r);
            }
        }
        let r = best.expect("at least one run");
        let wall = r.wall.as_secs_f64();
        let ratio = match first {
            None => {
                first = Some(wall);
                1.0
            }
            Some(f) => wall / f,
        };
        println!(
            "{:>3} {:>10.3} {:>10.0} {:>12} {:>10} {:>8.2}x",
            n,
            wall,
            args.duration / wall,
            r.stats.steps,
            r.stats.rhs_evals,
            ratio
        );
    }
    Ok(ExitCode::SUCCESS)
}
