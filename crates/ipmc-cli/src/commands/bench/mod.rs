//! `ipmc bench`: the simulator's speed benchmark (issue 2, "Performance"; issue 12). Runs
//! the embedded default scenario (the Table 4.1-4.3 vehicle, 4 V, 2 Hz, 60 s) for n = 2,
//! 3, 4 elements on one thread at the default accuracy target (and at optional extra
//! tolerances), and reports the work counts, the real-time factor and the cost growth
//! with n, all measured in one run so that the ratios are comparable on a noisy machine.
//! `--work-precision` measures cost against error for every scheme over a range of
//! tolerances (`work_precision.rs`) and runs the reference problems of
//! `solver::test_problems`. `--closed-loop` measures 300 s of a 20 Hz closed loop
//! (`closed_loop.rs`).
//!
//! Two clocks are read: wall time, and the CPU time of the benchmarking thread (Linux
//! `/proc/thread-self/schedstat`), which does not count the time other processes take
//! the core away. On an idle core both agree; on a loaded one only the CPU time is
//! reproducible. The step and right-hand-side counts are exact and do not depend on the
//! machine at all.

use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};

use std::path::PathBuf;

use ipmc_model::sim;
use ipmc_model::solver::SolverOptions;

use crate::progress::Progress;
use crate::scenario;

mod closed_loop;
mod work_precision;

/// The real-time factor issue 12 asks for at n = 2 and the default accuracy.
const TARGET_RTF: f64 = 1000.0;
/// The largest cost growth from the first to the last element count issue 12 allows.
const TARGET_GROWTH: f64 = 2.0;

/// Options of `ipmc bench`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  cargo run --release -p ipmc-cli -- bench
  ipmc bench --rtol 1e-6 --elements 2,3,4,5 --repeat 5
  ipmc bench --rtol 1e-3 --max-step 0.05 --duration 20
  ipmc bench --work-precision --svg work-precision.svg
  ipmc bench --closed-loop

The first table is the default accuracy target (solver.accuracy: 0.1 mm, 1e-4 rad over
60 s); each --rtol adds one at that tolerance (atol 1e-9, max step 0.01 s unless
--max-step). Per element count: accepted and rejected steps,
right-hand sides and Jacobians (exact counts), wall and thread-CPU seconds (best of
--repeat runs), the real-time factor by wall and by CPU time, the CPU-time growth
against the first element count, and the run's net speed (mm/s) so that a faster setting
can be judged by what it costs in accuracy. Build with --release: a debug build is
about 20 times slower.")]
pub struct Args {
    /// Extra relative tolerances (tolerance-driven settings, atol 1e-9), comma separated;
    /// each gets its own table after the default accuracy target's.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1e-6])]
    pub rtol: Vec<f64>,
    /// Element counts to run, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![2usize, 3, 4])]
    pub elements: Vec<usize>,
    /// Runs per setting; the fastest is reported (the machine is shared and noisy).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Simulated duration, s.
    #[arg(long, default_value_t = 60.0)]
    pub duration: f64,
    /// Largest integrator step of the --rtol tables, s (default 0.01).
    #[arg(long)]
    pub max_step: Option<f64>,
    /// Cost against error for every scheme over a range of tolerances, against a tight
    /// reference (one run each), then the reference problems of `solver::test_problems`.
    #[arg(long)]
    pub work_precision: bool,
    /// With --work-precision: write the error-against-cost plot (log-log) here.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// With --work-precision: skip the reference problems.
    #[arg(long)]
    pub no_problems: bool,
    /// With --work-precision: only the rows of the accuracy targets (the calibration of
    /// `solver.accuracy`), not the scheme-by-tolerance grid.
    #[arg(long)]
    pub targets_only: bool,
    /// 300 s of the ch 5 closed loop at 20 Hz (every update restarts the integrator),
    /// on the default fin and with 0.0005 and 0.002 s of fin damping, instead of the
    /// open-loop tables.
    #[arg(long, conflicts_with = "work_precision")]
    pub closed_loop: bool,
}

/// One measured setting.
#[derive(Debug, Clone)]
struct Measured {
    wall: Duration,
    cpu: Option<Duration>,
    run: sim::Run,
}

impl Measured {
    /// CPU time when the platform reports it, wall time otherwise.
    fn cost_s(&self) -> f64 {
        self.cpu.unwrap_or(self.wall).as_secs_f64()
    }
}

/// Runs `ipmc bench`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.repeat == 0 {
        anyhow::bail!("--repeat must be at least 1 (3 is the default)");
    }
    if args.elements.is_empty() || args.elements.contains(&0) {
        anyhow::bail!(
            "--elements must name at least one element count, each at least 1 (for example 2,3,4)"
        );
    }
    if !(args.duration.is_finite() && args.duration > 0.0) {
        anyhow::bail!(
            "--duration must be a positive number of seconds, got {}",
            args.duration
        );
    }
    if cfg!(debug_assertions) {
        eprintln!("note: this is a debug build; run `cargo run --release -p ipmc-cli -- bench` for numbers worth reporting");
    }
    let base = scenario::load(None, &[])?;
    if args.work_precision {
        return run_work_precision(&args, &base);
    }
    if args.closed_loop {
        return run_closed_loop(&base);
    }
    let cpu_clock = thread_cpu_time().is_some();
    println!(
        "ipmc bench: {}, {:.0} s simulated, best of {} runs, one thread{}",
        base.name(),
        args.duration,
        args.repeat,
        if cpu_clock {
            ""
        } else {
            " (no thread CPU clock on this platform: cpu = wall)"
        }
    );
    // The default accuracy target first, then one tolerance-driven table per --rtol.
    let mut settings = vec![(
        "default accuracy target (0.1 mm, 1e-4 rad)".to_string(),
        SolverOptions::default(),
    )];
    for &rtol in &args.rtol {
        let solver = SolverOptions {
            rtol,
            max_step_s: args.max_step.unwrap_or(0.01),
            ..SolverOptions::tight()
        };
        solver
            .validate()
            .map_err(|e| anyhow::anyhow!("--rtol {rtol:e} / --max-step: {e}"))?;
        settings.push((format!("rtol {rtol:e}"), solver));
    }
    let total = (settings.len() * args.elements.len() * args.repeat) as u64;
    // Ctrl-C or SIGTERM: the run in progress finishes, and the rows measured so far are
    // printed before the exit with 130/143.
    crate::shutdown::install();
    let mut done_runs = 0u64;
    let progress = Progress::new(total, "bench");
    let mut first_rtf: Option<(String, f64)> = None;
    let mut growths = Vec::new();
    // The tables go to standard output once the runs are done (the progress bar owns
    // standard error meanwhile).
    let mut lines = Vec::new();
    'settings: for (name, solver) in &settings {
        let rtol = solver.rtol;
        lines.push(format!(
            "\n{name}: rtol {rtol:.2e}, atol {:.2e}, max step {} s:",
            solver.atol, solver.max_step_s
        ));
        lines.push(format!(
            "{:>3} {:>8} {:>7} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>10}",
            "n",
            "steps",
            "rejects",
            "rhs",
            "jacs",
            "wall_s",
            "cpu_s",
            "rtf_wall",
            "rtf_cpu",
            "growth",
            "speed_mm/s"
        ));
        let mut first_cost: Option<f64> = None;
        for &n in &args.elements {
            let mut cfg = base.model.clone();
            cfg.elements = n;
            let mut best: Option<Measured> = None;
            for _ in 0..args.repeat {
                if crate::shutdown::requested() {
                    break 'settings;
                }
                let (run, wall, cpu) = timed(|| {
                    sim::run(
                        &cfg,
                        vec![],
                        solver,
                        Arc::new(base.file.input.clone()),
                        args.duration,
                        base.file.output.sample_rate_hz,
                        &mut |_| {},
                    )
                });
                let run = run.map_err(|e| anyhow::anyhow!("n = {n}, rtol {rtol:e}: {e}"))?;
                let m = Measured { wall, cpu, run };
                if best
                    .as_ref()
                    .map(|b| m.cost_s() < b.cost_s())
                    .unwrap_or(true)
                {
                    best = Some(m);
                }
                progress.inc(1);
                done_runs += 1;
            }
            let m = best.expect("at least one run");
            let cost = m.cost_s();
            let growth = match first_cost {
                None => {
                    first_cost = Some(cost);
                    1.0
                }
                Some(f) => cost / f,
            };
            let rtf_wall = args.duration / m.wall.as_secs_f64();
            let rtf_cpu = args.duration / cost;
            if first_rtf.is_none() {
                first_rtf = Some((name.clone(), rtf_cpu));
            }
            let s = &m.run.stats;
            lines.push(format!(
                "{:>3} {:>8} {:>7} {:>9} {:>8} {:>8.3} {:>8.3} {:>8.0} {:>8.0} {:>6.2}x {:>10.4}",
                n,
                s.steps,
                s.rejected,
                s.rhs_evals,
                s.jacobian_evals,
                m.wall.as_secs_f64(),
                cost,
                rtf_wall,
                rtf_cpu,
                growth,
                m.run.summary.net_speed_mps * 1e3
            ));
            if Some(&n) == args.elements.last() && args.elements.len() > 1 {
                growths.push((name.clone(), growth));
            }
        }
    }
    progress.finish();
    for line in &lines {
        println!("{line}");
    }
    if crate::shutdown::requested() {
        return Err(anyhow::Error::new(crate::shutdown::Interrupted).context(format!(
            "stopped after {done_runs} of {total} runs; the rows above are complete (best of {} runs each)",
            args.repeat
        )));
    }
    // The targets, stated against what was measured.
    println!();
    if let Some((name, rtf)) = first_rtf {
        println!(
            "target: n = {} at the {name} runs at {rtf:.0}x real time (CPU time); issue 12 asks >= {TARGET_RTF:.0}x at n = 2 ({})",
            args.elements[0],
            if rtf >= TARGET_RTF { "met" } else { "not met" }
        );
    }
    for (name, g) in growths.into_iter().take(1) {
        println!(
            "target: cost growth n = {} -> {} at the {name} is {g:.2}x; issue 12 asks <= {TARGET_GROWTH:.0}x ({})",
            args.elements[0],
            args.elements[args.elements.len() - 1],
            if g <= TARGET_GROWTH { "met" } else { "not met" }
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `ipmc bench --work-precision`: the table, the targets at the default accuracy, the
/// plot and the reference problems.
fn run_work_precision(args: &Args, base: &scenario::Scenario) -> anyhow::Result<ExitCode> {
    let mut settings = work_precision::settings();
    if args.targets_only {
        settings.retain(work_precision::is_calibration);
    }
    println!(
        "ipmc bench --work-precision: {}, {:.0} s simulated, n = {:?}, one run per setting on one thread; errors against Rodas5P at rtol 1e-10 (position and tip in m, heading in rad)",
        base.name(),
        args.duration,
        args.elements
    );
    crate::shutdown::install();
    let rows = work_precision::measure(base, &args.elements, args.duration, &settings)?;
    for line in work_precision::table(&rows, args.duration) {
        println!("{line}");
    }
    let default = SolverOptions::default();
    let at_default: Vec<&work_precision::Row> = rows
        .iter()
        .filter(|r| r.setting.solver == default)
        .collect();
    if let Some(accuracy) = default.accuracy {
        println!();
        for r in &at_default {
            let ok = r.errors.position_max_m <= accuracy.position_m
                && r.errors.heading_max_rad <= accuracy.heading_rad;
            println!(
                "target: n = {} at the default accuracy: position error {:.2e} m (<= {:e}), heading {:.2e} rad (<= {:e}): {}; {:.0}x real time (CPU)",
                r.elements,
                r.errors.position_max_m,
                accuracy.position_m,
                r.errors.heading_max_rad,
                accuracy.heading_rad,
                if ok { "met" } else { "NOT met" },
                args.duration / r.cpu.as_secs_f64().max(1e-12)
            );
        }
    }
    if let (Some(first), Some(last)) = (at_default.first(), at_default.last()) {
        if first.elements != last.elements {
            let g = last.cpu.as_secs_f64() / first.cpu.as_secs_f64().max(1e-12);
            println!(
                "target: cost growth n = {} -> {} at the default accuracy is {g:.2}x (CPU time), issue 12 asks <= {TARGET_GROWTH:.0}x ({})",
                first.elements,
                last.elements,
                if g <= TARGET_GROWTH { "met" } else { "not met" }
            );
        }
    }
    if let Some(path) = &args.svg {
        work_precision::figure(
            &rows,
            &format!("ipmc bench --work-precision: {}", base.name()),
        )
        .save(path)?;
        eprintln!("wrote {}", path.display());
    }
    if crate::shutdown::requested() {
        return Err(
            anyhow::Error::new(crate::shutdown::Interrupted).context(format!(
                "stopped after {} of {} settings; the rows above are complete",
                rows.len(),
                args.elements.len() * settings.len()
            )),
        );
    }
    if !args.no_problems {
        println!("\nreference problems (solver::test_problems; error at the end in tolerances):");
        print!("{}", ipmc_model::solver::test_problems::bench_report());
    }
    Ok(ExitCode::SUCCESS)
}

/// `ipmc bench --closed-loop`: the settings of `closed_loop::settings`, then the tight run
/// for the error columns.
fn run_closed_loop(base: &scenario::Scenario) -> anyhow::Result<ExitCode> {
    crate::shutdown::install();
    let settings = closed_loop::settings(base.model.fin.internal_damping_s);
    let progress = Progress::new(settings.len() as u64 + 1, "closed loop");
    let rows = closed_loop::measure(&settings, &mut || progress.inc(1))?;
    progress.finish();
    for line in closed_loop::table(&rows) {
        println!("{line}");
    }
    if crate::shutdown::requested() {
        return Err(
            anyhow::Error::new(crate::shutdown::Interrupted).context(format!(
                "stopped after {} of {} runs; the rows above are complete",
                rows.len(),
                settings.len()
            )),
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `f`'s result, its wall time and the calling thread's CPU time over it (`None` where
/// the platform has no thread clock).
pub(crate) fn timed<T>(f: impl FnOnce() -> T) -> (T, Duration, Option<Duration>) {
    let (w, c) = (Instant::now(), thread_cpu_time());
    let out = f();
    let cpu = c.and_then(|c| Some(thread_cpu_time()?.saturating_sub(c)));
    (out, w.elapsed(), cpu)
}

/// CPU time consumed by the calling thread, from Linux's
/// `/proc/thread-self/schedstat` (nanoseconds on the CPU, first field); `None` where
/// that file does not exist.
pub(crate) fn thread_cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    parse_schedstat(&text)
}

/// The first field of a `schedstat` line, nanoseconds.
fn parse_schedstat(text: &str) -> Option<Duration> {
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedstat_first_field_is_cpu_nanoseconds() {
        assert_eq!(
            parse_schedstat("123456789 2000 17\n"),
            Some(Duration::from_nanos(123_456_789))
        );
        assert_eq!(parse_schedstat(""), None);
        assert_eq!(parse_schedstat("x 1 2"), None);
    }

    #[test]
    fn thread_cpu_time_advances_with_work() {
        // On Linux the clock exists and counts this thread's own work.
        if let Some(a) = thread_cpu_time() {
            let mut x = 0.0f64;
            for k in 0..2_000_000 {
                x += (k as f64).sqrt();
            }
            assert!(x > 0.0);
            let b = thread_cpu_time().expect("the clock stays available");
            assert!(b > a, "{a:?} -> {b:?}");
        }
    }
}
