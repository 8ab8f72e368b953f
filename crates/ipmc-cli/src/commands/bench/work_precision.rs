//! `ipmc bench --work-precision`: cost against error for every integrator over a range of
//! tolerances, n = 2, 3, 4 elements, on the default scenario (issue 12).
//!
//! Each setting is run once on one thread and compared, sample by sample on the 50 Hz
//! output grid, with a tight reference run (Rodas5P at rtol 1e-10, atol 1e-13, max step
//! 2 ms) of the same element count: the head's position error (m), heading error (rad)
//! and the fin tip's error in the head's frame (m), each as the maximum over the run and
//! at its end. The accuracy targets of `solver.accuracy` appear as their own rows, so the
//! table is also the evidence for the calibration of `Accuracy::tolerances`.

use std::sync::Arc;
use std::time::Duration;

use ipmc_model::dynamics::Sample;
use ipmc_model::sim;
use ipmc_model::solver::{Accuracy, Method, SolverOptions, SolverStats};
use ipmc_model::ModelConfig;

use super::timed;
use crate::progress::Progress;
use crate::scenario::Scenario;
use crate::svg::{Figure, Plot, Scale, Series};

/// The tolerances of the calibration rows (Rodas5P, the accuracy target's step limit and
/// `atol = 1e-3 rtol`).
pub const CALIBRATION_RTOLS: [f64; 9] = [1e-2, 3e-3, 1e-3, 6e-4, 3e-4, 1e-4, 3e-5, 1e-5, 1e-6];

/// Is this a row of the accuracy targets or of their calibration?
pub fn is_calibration(s: &Setting) -> bool {
    s.solver.accuracy.is_some()
        || (s.solver.method == Method::Rosenbrock
            && s.solver.max_step_s == SolverOptions::default().max_step_s
            && s.solver.atol == s.solver.rtol * 1e-3)
}

/// One integrator setting of the work-precision table.
#[derive(Debug, Clone)]
pub struct Setting {
    /// What the row stands for: `accuracy 1e-4 m` or `rtol 1e-3`.
    pub label: String,
    /// The options run.
    pub solver: SolverOptions,
}

/// Errors of a run against the reference, on the common output grid.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Errors {
    /// Largest head position error, m.
    pub position_max_m: f64,
    /// Head position error at the end, m.
    pub position_end_m: f64,
    /// Largest heading error, rad.
    pub heading_max_rad: f64,
    /// Heading error at the end, rad.
    pub heading_end_rad: f64,
    /// Largest error of the tip in the head's frame, m.
    pub tip_max_m: f64,
    /// Tip error at the end, m.
    pub tip_end_m: f64,
}

/// Compares two runs sampled on the same grid (the shorter length is used).
pub fn compare(run: &[Sample], reference: &[Sample]) -> Errors {
    let mut e = Errors::default();
    for (a, r) in run.iter().zip(reference) {
        let p = (a.x_m - r.x_m).hypot(a.y_m - r.y_m);
        let h = (a.heading_rad - r.heading_rad).abs();
        let t = (a.tip_body.x - r.tip_body.x).hypot(a.tip_body.y - r.tip_body.y);
        e.position_max_m = e.position_max_m.max(p);
        e.heading_max_rad = e.heading_max_rad.max(h);
        e.tip_max_m = e.tip_max_m.max(t);
        (e.position_end_m, e.heading_end_rad, e.tip_end_m) = (p, h, t);
    }
    e
}

/// One measured row.
#[derive(Debug, Clone)]
pub struct Row {
    /// Element count.
    pub elements: usize,
    /// The setting.
    pub setting: Setting,
    /// Work counters.
    pub stats: SolverStats,
    /// Thread CPU time (wall time where the platform has no thread clock).
    pub cpu: Duration,
    /// Errors against the reference.
    pub errors: Errors,
}

/// The reference: Rodas5P far tighter than any setting of the table.
pub fn reference_solver() -> SolverOptions {
    SolverOptions {
        accuracy: None,
        rtol: 1e-10,
        atol: 1e-13,
        max_step_s: 2e-3,
        // The reference resolves every mode alike: it judges the weighted runs.
        top_mode_weight: Some(1.0),
        ..SolverOptions::default()
    }
}

/// The settings of the table: the accuracy targets, and each scheme over a range of
/// tolerances at the target's step limit and at the former fixed 0.01 s.
pub fn settings() -> Vec<Setting> {
    let mut out = Vec::new();
    for position_m in [1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 1e-6] {
        let accuracy = Accuracy {
            position_m,
            heading_rad: position_m,
        };
        out.push(Setting {
            label: format!(
                "accuracy {position_m:e} m{}",
                if position_m == 1e-4 { " (default)" } else { "" }
            ),
            solver: SolverOptions::from_accuracy(accuracy),
        });
    }
    let max_step = SolverOptions::default().max_step_s;
    let tolerance_row = |method: Method, rtol: f64, h: f64| Setting {
        label: format!("rtol {rtol:e}, max step {h} s"),
        solver: SolverOptions {
            method,
            accuracy: None,
            rtol,
            atol: rtol * 1e-3,
            max_step_s: h,
            ..SolverOptions::default()
        },
    };
    // The calibration rows of `Accuracy::tolerances`: Rodas5P at the target's step limit.
    for rtol in CALIBRATION_RTOLS {
        out.push(tolerance_row(Method::Rosenbrock, rtol, max_step));
    }
    let schemes: [(Method, &[f64], &[f64]); 4] = [
        (Method::Rosenbrock, &[1e-2, 1e-3, 1e-4, 1e-6], &[0.01]),
        (Method::Ros34pw2, &[1e-2, 1e-3, 1e-4], &[max_step, 0.01]),
        (
            Method::Rodas4,
            &[3e-3, 1e-3, 6e-4, 3e-4, 1e-4, 3e-5, 1e-5],
            &[max_step],
        ),
        (Method::Dopri5, &[1e-3, 1e-5], &[max_step]),
    ];
    for (method, rtols, steps) in schemes {
        for &rtol in rtols {
            for &h in steps {
                out.push(tolerance_row(method, rtol, h));
            }
        }
    }
    out
}

/// A run's samples, statistics and thread CPU time.
fn timed_run(
    cfg: &ModelConfig,
    sc: &Scenario,
    solver: &SolverOptions,
    duration_s: f64,
) -> anyhow::Result<(sim::Run, Duration)> {
    let (run, wall, cpu) = timed(|| {
        sim::run(
            cfg,
            vec![],
            solver,
            Arc::new(sc.file.input.clone()),
            duration_s,
            sc.file.output.sample_rate_hz,
            &mut |_| {},
        )
    });
    Ok((run?, cpu.unwrap_or(wall)))
}

/// Runs every setting for every element count against its reference; after Ctrl-C or
/// SIGTERM no new run starts and the rows measured so far are returned.
pub fn measure(
    sc: &Scenario,
    elements: &[usize],
    duration_s: f64,
    settings: &[Setting],
) -> anyhow::Result<Vec<Row>> {
    let progress = Progress::new(
        (elements.len() * (settings.len() + 1)) as u64,
        "work-precision",
    );
    let mut rows = Vec::new();
    'elements: for &n in elements {
        if crate::shutdown::requested() {
            break;
        }
        let mut cfg = sc.model.clone();
        cfg.elements = n;
        let (reference, _) = timed_run(&cfg, sc, &reference_solver(), duration_s)
            .map_err(|e| anyhow::anyhow!("n = {n}, reference run: {e}"))?;
        progress.inc(1);
        for s in settings {
            if crate::shutdown::requested() {
                break 'elements;
            }
            let (run, cpu) = timed_run(&cfg, sc, &s.solver, duration_s)
                .map_err(|e| anyhow::anyhow!("n = {n}, {}: {e}", s.label))?;
            progress.inc(1);
            rows.push(Row {
                elements: n,
                setting: s.clone(),
                errors: compare(&run.samples, &reference.samples),
                stats: run.stats,
                cpu,
            });
        }
    }
    progress.finish();
    Ok(rows)
}

/// The table, one line per row.
pub fn table(rows: &[Row], duration_s: f64) -> Vec<String> {
    let mut lines = vec![format!(
        "{:>2} {:<9} {:<36} {:>8} {:>7} {:>7} {:>8} {:>6} {:>8} {:>6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "n",
        "method",
        "setting",
        "rtol",
        "steps",
        "rejects",
        "rhs",
        "jacs",
        "cpu_ms",
        "rtf",
        "pos_max_m",
        "pos_end_m",
        "hdg_max",
        "hdg_end",
        "tip_max_m",
        "tip_end_m"
    )];
    for r in rows {
        let s = &r.stats;
        let e = &r.errors;
        let cpu_s = r.cpu.as_secs_f64();
        lines.push(format!(
            "{:>2} {:<9} {:<36} {:>8.1e} {:>7} {:>7} {:>8} {:>6} {:>8.1} {:>6.0} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e}",
            r.elements,
            r.setting.solver.method.scheme_name(),
            r.setting.label,
            r.setting.solver.rtol,
            s.steps,
            s.rejected,
            s.rhs_evals,
            s.jacobian_evals,
            cpu_s * 1e3,
            duration_s / cpu_s.max(1e-12),
            e.position_max_m,
            e.position_end_m,
            e.heading_max_rad,
            e.heading_end_rad,
            e.tip_max_m,
            e.tip_end_m
        ));
    }
    lines
}

/// Error against cost, log-log: one series per scheme (and the accuracy targets) and
/// element count.
pub fn figure(rows: &[Row], title: &str) -> Figure {
    let mut position = Plot::new(
        "head position: largest error against CPU time",
        "CPU time per 60 s run (ms)",
        "largest position error (m)",
    )
    .with_scales(Scale::Log, Scale::Log);
    let mut heading = Plot::new(
        "heading: largest error against CPU time",
        "CPU time per 60 s run (ms)",
        "largest heading error (rad)",
    )
    .with_scales(Scale::Log, Scale::Log);
    let mut keys: Vec<(usize, String)> = Vec::new();
    for r in rows {
        let k = (r.elements, series_name(r));
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    for (n, name) in keys {
        let mut pts: Vec<(f64, f64, f64)> = rows
            .iter()
            .filter(|r| r.elements == n && series_name(r) == name)
            .map(|r| {
                (
                    r.cpu.as_secs_f64() * 1e3,
                    r.errors.position_max_m,
                    r.errors.heading_max_rad,
                )
            })
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let label = format!("{name}, n = {n}");
        position.push(Series::line(
            &label,
            pts.iter().map(|p| (p.0, p.1)).collect(),
        ));
        heading.push(Series::line(
            &label,
            pts.iter().map(|p| (p.0, p.2)).collect(),
        ));
    }
    Figure::new(title).with(position).with(heading)
}

/// The series a row belongs to: the accuracy targets, or scheme and step limit.
fn series_name(r: &Row) -> String {
    if r.setting.label.starts_with("accuracy") {
        "accuracy target".into()
    } else {
        format!(
            "{} max step {} s",
            r.setting.solver.method.scheme_name(),
            r.setting.solver.max_step_s
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, x: f64, heading: f64) -> Sample {
        Sample {
            t_s: t,
            x_m: x,
            y_m: 0.0,
            heading_rad: heading,
            vx_mps: 0.0,
            vy_mps: 0.0,
            speed_mps: 0.0,
            yaw_rate_rad_s: 0.0,
            voltage_v: 0.0,
            current_a: 0.0,
            moment_nm: 0.0,
            tip: ipmc_model::math::Vec2::zeros(),
            nodes: vec![],
            tip_body: ipmc_model::math::Vec2::zeros(),
        }
    }

    #[test]
    fn errors_are_the_largest_and_the_last_differences() {
        let reference = vec![
            sample(0.0, 0.0, 0.0),
            sample(1.0, 1.0, 0.1),
            sample(2.0, 2.0, 0.2),
        ];
        let run = vec![
            sample(0.0, 0.0, 0.0),
            sample(1.0, 1.003, 0.1),
            sample(2.0, 2.001, 0.25),
        ];
        let e = compare(&run, &reference);
        assert!((e.position_max_m - 0.003).abs() < 1e-12, "{e:?}");
        assert!((e.position_end_m - 0.001).abs() < 1e-12, "{e:?}");
        assert!((e.heading_max_rad - 0.05).abs() < 1e-12, "{e:?}");
        assert_eq!(e.heading_end_rad, e.heading_max_rad);
        assert_eq!(e.tip_max_m, 0.0);
    }

    #[test]
    fn settings_include_the_default_target_and_every_scheme() {
        let s = settings();
        assert!(s.iter().any(|s| s.solver == SolverOptions::default()));
        for m in [Method::Rosenbrock, Method::Ros34pw2, Method::Dopri5] {
            assert!(s.iter().any(|s| s.solver.method == m), "{m:?}");
        }
        for s in &s {
            s.solver.validate().unwrap();
        }
    }
}
