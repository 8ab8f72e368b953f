//! `ipmc sweep`: the steady-state maps of ch 5 (fig 5.2 steady speed, fig 5.3 speed ripple,
//! fig 5.5 yaw against amplitude and bias) from a grid of open-loop runs of the nonlinear
//! model, in parallel, and the fit of `A_ss(v_ref)` as eq 5.3 does it (fig 5.6).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::{bail, Context};
use ipmc_control::speed_yaw::fit_steady_amplitude;
use ipmc_model::sim;
use ipmc_model::InputConfig;
use rayon::prelude::*;

use crate::progress::Progress;
use crate::scenario;
use crate::shutdown;
use crate::svg::{Figure, Plot, Series};
use crate::table::TableWriter;

/// Options of `ipmc sweep`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Examples:\n  ipmc sweep scenarios/vehicle-4v.yaml --amplitude 1:5:9 --bias 0:1:3 --out map.csv --svg map.svg\n  ipmc sweep --amplitude 2:4:5 --bias 0:0:1 --duration 40      # zero-bias row only: the A_ss fit of eq 5.3\n\nEach grid point is an open-loop run of the scenario's model driven by V = B + A sin(2 pi f t);\nthe steady numbers are averaged over the last fifth of the run (whole drive periods).\nThe zero-bias row gives the cubic A_ss(v_ref) of eq 5.3, printed as a `steady_amplitude:`\nsection for a `kind: proportional` or `kind: pi` controller."
)]
pub struct Args {
    /// The scenario (model, solver); the embedded default vehicle when omitted.
    pub scenario: Option<PathBuf>,
    /// Amplitudes `start:stop:count`, V.
    #[arg(long, default_value = "1:5:9")]
    pub amplitude: String,
    /// Biases `start:stop:count`, V.
    #[arg(long, default_value = "0:1:3")]
    pub bias: String,
    /// Drive frequency, Hz.
    #[arg(long, default_value_t = 2.0)]
    pub frequency_hz: f64,
    /// Length of each run, s (the scenario's `duration_s` when omitted).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Output sample rate of each run, Hz.
    #[arg(long, default_value_t = 20.0)]
    pub sample_rate_hz: f64,
    /// Degree of the A_ss(v) polynomial (eq 5.3 is a cubic).
    #[arg(long, default_value_t = 3)]
    pub degree: usize,
    /// Write the map as CSV.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the maps as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Override scenario fields, `key.path=value` (repeatable).
    #[arg(long = "set")]
    pub sets: Vec<String>,
}

/// Parses `start:stop:count` into `count` evenly spaced values.
fn parse_range(text: &str, flag: &str) -> anyhow::Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let hint = format!("{flag} takes start:stop:count, for example {flag} 1:5:9");
    if parts.len() != 3 {
        bail!("{flag} `{text}`: expected three fields separated by `:`\n   = hint: {hint}");
    }
    let a: f64 = parts[0].trim().parse().with_context(|| {
        format!(
            "{flag} `{text}`: start `{}` is not a number; {hint}",
            parts[0]
        )
    })?;
    let b: f64 = parts[1].trim().parse().with_context(|| {
        format!(
            "{flag} `{text}`: stop `{}` is not a number; {hint}",
            parts[1]
        )
    })?;
    let n: usize = parts[2].trim().parse().with_context(|| {
        format!(
            "{flag} `{text}`: count `{}` is not a whole number; {hint}",
            parts[2]
        )
    })?;
    if n == 0 || !a.is_finite() || !b.is_finite() {
        bail!("{flag} `{text}`: count must be at least 1 and the ends finite\n   = hint: {hint}");
    }
    if n == 1 && a != b {
        bail!("{flag} `{text}`: one point needs start = stop\n   = hint: {hint}");
    }
    Ok((0..n)
        .map(|k| {
            if n == 1 {
                a
            } else {
                a + (b - a) * k as f64 / (n - 1) as f64
            }
        })
        .collect())
}

/// One grid point's steady numbers.
#[derive(Debug, Clone, Copy)]
struct Point {
    amplitude_v: f64,
    bias_v: f64,
    mean_speed_mps: f64,
    net_speed_mps: f64,
    speed_ripple_mps: f64,
    heading_rate_rad_s: f64,
}

const COLUMNS: [&str; 6] = [
    "amplitude_v",
    "bias_v",
    "mean_speed_mps",
    "net_speed_mps",
    "speed_ripple_mps",
    "heading_rate_rad_s",
];

/// One grid point: an open-loop run at `V = b + a sin(2 pi f t)` and its steady numbers.
fn run_point(
    sc: &scenario::Scenario,
    args: &Args,
    a: f64,
    b: f64,
    duration_s: f64,
    progress: &Progress,
) -> anyhow::Result<Point> {
    let input = Arc::new(InputConfig::sine(a, b, args.frequency_hz));
    let r = sim::run(
        &sc.model,
        vec![],
        &sc.file.solver,
        input,
        duration_s,
        args.sample_rate_hz,
        &mut |_| {},
    )
    .with_context(|| format!("the run at A = {a} V, B = {b} V failed"))?;
    progress.inc(1);
    let s = r.summary;
    Ok(Point {
        amplitude_v: a,
        bias_v: b,
        mean_speed_mps: s.mean_speed_mps,
        net_speed_mps: s.net_speed_mps,
        speed_ripple_mps: s.speed_ripple_mps,
        heading_rate_rad_s: s.heading_rate_rad_s,
    })
}

/// Runs `ipmc sweep`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let amplitudes = parse_range(&args.amplitude, "--amplitude")?;
    let biases = parse_range(&args.bias, "--bias")?;
    if let Some((k, a)) = amplitudes
        .iter()
        .enumerate()
        .find(|(_, a)| **a < 0.0 || **a > 5.0)
    {
        bail!("--amplitude: value {a} V (point {k}) is outside 0..5 V, the fin's voltage limit (ch 5)");
    }
    if !(args.frequency_hz.is_finite() && args.frequency_hz > 0.0) {
        bail!(
            "--frequency-hz {}: must be a positive number of hertz",
            args.frequency_hz
        );
    }
    if args.degree == 0 {
        bail!("--degree 0: the A_ss(v) fit needs degree 1 or more (eq 5.3 is a cubic)");
    }
    let sc = scenario::load(args.scenario.as_deref(), &args.sets)?;
    let duration_s = args.duration.unwrap_or(sc.file.duration_s);
    if !(duration_s.is_finite() && duration_s > 0.0) {
        bail!("--duration {duration_s}: must be a positive number of seconds");
    }
    let grid: Vec<(f64, f64)> = amplitudes
        .iter()
        .flat_map(|&a| biases.iter().map(move |&b| (a, b)))
        .collect();
    eprintln!(
        "sweeping {} points ({} amplitudes x {} biases), {duration_s} s each, on {} threads",
        grid.len(),
        amplitudes.len(),
        biases.len(),
        rayon::current_num_threads()
    );
    // Ctrl-C or SIGTERM: the points already running finish, no new one starts, and the map
    // of the finished points is written (the sidecar says it is partial).
    shutdown::install();
    let progress = Progress::new(grid.len() as u64, "sweep");
    let results: Vec<Option<anyhow::Result<Point>>> = grid
        .par_iter()
        .map(|&(a, b)| {
            if shutdown::requested() {
                return None;
            }
            Some(run_point(&sc, &args, a, b, duration_s, &progress))
        })
        .collect();
    progress.finish();
    let planned = grid.len();
    let points: Vec<Point> = results
        .into_iter()
        .flatten()
        .collect::<anyhow::Result<_>>()?;
    let interrupted = points.len() < planned;
    if interrupted {
        eprintln!(
            "stopped after {} of {planned} points; writing the map of those",
            points.len()
        );
    }

    println!(
        "{:>8} {:>7} {:>13} {:>12} {:>13} {:>15}",
        "A_V", "B_V", "speed_mm_s", "net_mm_s", "ripple_mm_s", "yaw_rate_deg_s"
    );
    for p in &points {
        println!(
            "{:>8.3} {:>7.3} {:>13.4} {:>12.4} {:>13.4} {:>15.4}",
            p.amplitude_v,
            p.bias_v,
            p.mean_speed_mps * 1e3,
            p.net_speed_mps * 1e3,
            p.speed_ripple_mps * 1e3,
            p.heading_rate_rad_s.to_degrees()
        );
    }

    // Eq 5.3 from the row with the smallest bias magnitude.
    let b0 = biases
        .iter()
        .copied()
        .fold(f64::INFINITY, |m, b| if b.abs() < m.abs() { b } else { m });
    let row: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.bias_v == b0)
        .map(|p| (p.amplitude_v, p.mean_speed_mps))
        .collect();
    let fit = fit_steady_amplitude(&row, args.degree);
    match &fit {
        Ok(f) => {
            let c = &f.config.coefficients;
            let terms: Vec<String> = c
                .iter()
                .enumerate()
                .map(|(k, ck)| {
                    let p = c.len() - 1 - k;
                    match p {
                        0 => format!("{ck:+.5e}"),
                        1 => format!("{ck:+.5e} v"),
                        _ => format!("{ck:+.5e} v^{p}"),
                    }
                })
                .collect();
            println!("\nA_ss(v) fitted at B = {b0} V (eq 5.3 form), RMS residual {:.4} V over {} points:", f.rms_residual_v, f.points.len());
            println!("  A_ss = {}   (v in m/s, A in V)", terms.join(" "));
            println!(
                "  valid for {:.4e} <= v_ref <= {:.4e} m/s (seed eq 5.3: 1.86e-3 to 10.6e-3)",
                f.config.speed_min_mps, f.config.speed_max_mps
            );
            println!("controller section:\n  steady_amplitude:\n    coefficients: [{}]\n    speed_min_mps: {:.6e}\n    speed_max_mps: {:.6e}", c.iter().map(|x| format!("{x:.6e}")).collect::<Vec<_>>().join(", "), f.config.speed_min_mps, f.config.speed_max_mps);
        }
        Err(e) => println!("\nno A_ss(v) fit: {e}"),
    }

    if let Some(path) = &args.out {
        let comment = format!(
            "ipmc sweep of {}: A {}, B {}, {duration_s} s per run",
            sc.name(),
            args.amplitude,
            args.bias
        );
        let mut w = TableWriter::create_with_comments(path, &[&comment], &COLUMNS)?;
        for p in &points {
            w.write_row(&[
                p.amplitude_v,
                p.bias_v,
                p.mean_speed_mps,
                p.net_speed_mps,
                p.speed_ripple_mps,
                p.heading_rate_rad_s,
            ])?;
        }
        if interrupted {
            if let Some(m) = w.meta_mut() {
                m.set(
                    "partial",
                    serde_json::json!({
                        "reason": "stopped by a signal before every point ran",
                        "points_done": points.len(),
                        "points_planned": planned,
                    }),
                );
            }
        }
        let n = w.finish()?;
        eprintln!("wrote {n} rows to {}", path.display());
    }
    if let Some(path) = &args.svg {
        let mut speed = Plot::new("steady speed (fig 5.2)", "amplitude A (V)", "speed (mm/s)");
        let mut ripple = Plot::new(
            "speed ripple (fig 5.3)",
            "amplitude A (V)",
            "half peak-to-peak (mm/s)",
        );
        let mut yaw = Plot::new("yaw rate (fig 5.5)", "amplitude A (V)", "yaw rate (deg/s)");
        for &b in &biases {
            let row: Vec<&Point> = points.iter().filter(|p| p.bias_v == b).collect();
            let name = format!("B = {b} V");
            speed.push(Series::line(
                &name,
                row.iter()
                    .map(|p| (p.amplitude_v, p.mean_speed_mps * 1e3))
                    .collect(),
            ));
            ripple.push(Series::line(
                &name,
                row.iter()
                    .map(|p| (p.amplitude_v, p.speed_ripple_mps * 1e3))
                    .collect(),
            ));
            yaw.push(Series::line(
                &name,
                row.iter()
                    .map(|p| (p.amplitude_v, p.heading_rate_rad_s.to_degrees()))
                    .collect(),
            ));
        }
        let mut fig = Figure::new(&format!("ipmc sweep: {}", sc.name()))
            .with(speed)
            .with(ripple)
            .with(yaw);
        if let Ok(f) = &fit {
            let mut ass = Plot::new(
                "A_ss(v_ref) (fig 5.6, eq 5.3)",
                "steady speed v_ref (mm/s)",
                "amplitude A_ss (V)",
            );
            ass.push(Series::markers(
                "simulated",
                f.points.iter().map(|(v, a)| (v * 1e3, *a)).collect(),
            ));
            let (lo, hi) = (f.config.speed_min_mps, f.config.speed_max_mps);
            ass.push(Series::line(
                "fitted",
                (0..=50)
                    .map(|k| lo + (hi - lo) * k as f64 / 50.0)
                    .map(|v| (v * 1e3, f.config.polynomial(v)))
                    .collect(),
            ));
            let seed = ipmc_control::speed_yaw::SteadyAmplitudeConfig::default();
            ass.push(Series::dashed(
                "seed eq 5.3",
                (0..=50)
                    .map(|k| 1.86e-3 + (10.6e-3 - 1.86e-3) * k as f64 / 50.0)
                    .map(|v| (v * 1e3, seed.polynomial(v)))
                    .collect(),
            ));
            fig.push(ass);
        }
        fig.save(path)?;
        eprintln!("wrote {}", path.display());
    }
    if interrupted {
        return Err(anyhow::Error::new(shutdown::Interrupted).context(format!(
            "stopped after {} of {planned} points; the map of those was written",
            points.len()
        )));
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_and_bad_ones_are_explained() {
        assert_eq!(
            parse_range("1:5:5", "--amplitude").unwrap(),
            vec![1.0, 2.0, 3.0, 4.0, 5.0]
        );
        assert_eq!(parse_range("0:0:1", "--bias").unwrap(), vec![0.0]);
        let e = parse_range("1:5", "--amplitude").unwrap_err().to_string();
        assert!(e.contains("start:stop:count"), "{e}");
        let e = format!("{:#}", parse_range("1:x:3", "--bias").unwrap_err());
        assert!(e.contains("stop `x` is not a number"), "{e}");
        assert!(parse_range("1:2:0", "--bias").is_err());
    }
}
