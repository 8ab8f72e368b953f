//! `ipmc bench --closed-loop`: the cost of a closed loop (issue 12's "300 s of closed-loop
//! path tracking < 1 s"). The ch 5 proportional laws (eq 5.2-5.5, `scenarios/control-ch5.yaml`,
//! compiled in) steer the tethered vehicle for 300 s at 20 Hz; every controller update
//! installs a new drive `V = B + A sin(2 pi f t)` and restarts the integrator there, as the
//! tracking of `ipmc plan --track` does.
//!
//! Each update changes the voltage by a jump; charge and moment stay continuous (eq 2.6),
//! but the moment's rate jumps, and that kink rings the beam's top modes (ch 3), which
//! nothing but the water's resistive drag damps on the default fin
//! (`fin.internal_damping_s = 0`). The benchmark runs the same loop with a few values of
//! the fin's Kelvin-Voigt damping beside the default, so the table shows how much of the
//! cost is that ringing rather than the number of updates. In closed loop the error norm
//! weighs the top modes down (`solver.top_mode_weight`, `ipmc_model::sim`'s
//! `top_modes.rs`); the table shows the default, the plain norm on the same fin, and the
//! damped fins with the plain norm, with the error of the first two against a tight run.

use std::time::Duration;

use ipmc_control::closed_loop::{self, SimVehicle};
use ipmc_control::reference::ReferenceSchedule;
use ipmc_model::sim::Simulator;
use ipmc_model::solver::CLOSED_LOOP_TOP_MODE_WEIGHT;

use super::timed;
use crate::scenario;

/// The closed loop benchmarked: ch 5's proportional speed and heading laws.
const SCENARIO: &str = include_str!("../../../../../scenarios/control-ch5.yaml");
/// The simulated duration issue 12 states its closed-loop target for, s.
pub const DURATION_S: f64 = 300.0;
/// Issue 12's target for 300 s of closed loop, s of CPU time on one core.
pub const TARGET_S: f64 = 1.0;

/// One setting of the benchmark: the fin's damping and the top modes' error weight.
#[derive(Debug, Clone, Copy)]
pub struct Setting {
    /// The fin's Kelvin-Voigt damping, s (the default model has 0).
    pub damping_s: f64,
    /// `solver.top_mode_weight`: `None` is the closed loop's default
    /// (`CLOSED_LOOP_TOP_MODE_WEIGHT`), `Some(1.0)` the plain error norm.
    pub top_mode_weight: Option<f64>,
}

/// The settings of the table: the default fin first (its row carries the target), then
/// the plain norm on it (what the weighting saves), then the damped fins that show what
/// the plain norm's cost is made of.
pub fn settings(default_damping_s: f64) -> Vec<Setting> {
    let s = |damping_s, top_mode_weight| Setting {
        damping_s,
        top_mode_weight,
    };
    vec![
        s(default_damping_s, None),
        s(default_damping_s, Some(1.0)),
        s(0.0005, Some(1.0)),
        s(0.002, Some(1.0)),
    ]
}

/// One closed-loop run's counts, clocks and error.
#[derive(Debug, Clone)]
pub struct Row {
    /// What was run.
    pub setting: Setting,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected step attempts.
    pub rejected: usize,
    /// Right-hand sides.
    pub rhs: usize,
    /// Controller updates (each one a restart of the integrator).
    pub updates: usize,
    /// Wall time.
    pub wall: Duration,
    /// Thread CPU time (wall time where the platform has no thread clock).
    pub cpu: Duration,
    /// Mean speed over the last 60 s, m/s.
    pub late_speed_mps: f64,
    /// The head's position at the end and its heading at every update, from the run at
    /// the tight settings on the same fin (`None` for a fin without a reference run):
    /// the largest heading difference (rad) and the final position difference (m).
    pub error: Option<(f64, f64)>,
    /// The final position (m) and the heading at every update (rad).
    trace: (Vec<f64>, Vec<f64>),
}

/// One run of the loop for [`DURATION_S`] with `setting` and `solver` overrides.
fn run_one(setting: Setting, solver_sets: &[String]) -> anyhow::Result<Row> {
    let d = setting.damping_s;
    let mut sets = vec![
        format!("duration_s={DURATION_S}"),
        format!("model.fin.internal_damping_s={d}"),
    ];
    if let Some(w) = setting.top_mode_weight {
        sets.push(format!("solver.top_mode_weight={w}"));
    }
    sets.extend(solver_sets.iter().cloned());
    let sc = scenario::load_embedded(SCENARIO, "scenarios/control-ch5.yaml", &sets)?;
    let ctrl_cfg = sc
        .file
        .controller
        .as_ref()
        .expect("control-ch5.yaml has a controller");
    let mut controller = sc.build_controller(ctrl_cfg)?;
    let reference = ReferenceSchedule::from_config(&sc.file.reference, "reference")?;
    let limit_v = sc.file.input.limit_v();
    let rest = SimVehicle::rest_drive(limit_v);
    let sim = Simulator::new(&sc.model, vec![], &sc.file.solver, rest)?;
    let mut vehicle = SimVehicle::new(sim, limit_v);
    let (record, wall, cpu) = timed(|| {
        closed_loop::run(
            &mut vehicle,
            controller.as_mut(),
            &reference,
            &sc.file.closed_loop,
            DURATION_S,
            &mut |_, _, _| {},
        )
    });
    let record = record.map_err(|e| anyhow::anyhow!("closed loop with fin damping {d} s: {e}"))?;
    let late: Vec<f64> = record
        .window(DURATION_S - 60.0, DURATION_S + 1.0)
        .map(|s| s.measurement.speed_mps)
        .collect();
    let headings = record
        .samples
        .iter()
        .map(|s| s.measurement.heading_rad)
        .collect();
    let s = vehicle.simulator().stats();
    Ok(Row {
        setting,
        steps: s.steps,
        rejected: s.rejected,
        rhs: s.rhs_evals,
        updates: (DURATION_S / sc.file.closed_loop.control_period_s).round() as usize,
        wall,
        cpu: cpu.unwrap_or(wall),
        late_speed_mps: late.iter().sum::<f64>() / late.len().max(1) as f64,
        error: None,
        trace: (vehicle.simulator().state()[..2].to_vec(), headings),
    })
}

/// The tight settings of the reference run (rtol 1e-8, atol 1e-11, plain norm: about 10
/// times more steps than the default, so it costs most of the benchmark's time).
const REFERENCE_SETS: [&str; 3] = [
    "solver.rtol=1e-8",
    "solver.atol=1e-11",
    "solver.top_mode_weight=1",
];

/// Runs the closed loop for [`DURATION_S`] once per setting, on the calling thread, and
/// once at the tight settings on the default fin for the error columns; `done()` after
/// each run (a progress bar).
pub fn measure(settings: &[Setting], done: &mut dyn FnMut()) -> anyhow::Result<Vec<Row>> {
    let mut rows = Vec::new();
    for &setting in settings {
        rows.push(run_one(setting, &[])?);
        done();
        if crate::shutdown::requested() {
            return Ok(rows);
        }
    }
    if let Some(first) = settings.first() {
        let tight: Vec<String> = REFERENCE_SETS.iter().map(|s| s.to_string()).collect();
        let reference = run_one(*first, &tight)?;
        done();
        let (ref_xy, ref_h) = &reference.trace;
        for r in rows
            .iter_mut()
            .filter(|r| r.setting.damping_s == first.damping_s)
        {
            let (xy, h) = &r.trace;
            let pos = (xy[0] - ref_xy[0]).hypot(xy[1] - ref_xy[1]);
            let hdg = h
                .iter()
                .zip(ref_h)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            r.error = Some((hdg, pos));
        }
    }
    Ok(rows)
}

/// The table of [`measure`]'s rows and the target line (of the first row, the default).
pub fn table(rows: &[Row]) -> Vec<String> {
    let mut lines = vec![
        format!(
            "closed loop: ch 5 proportional laws (scenarios/control-ch5.yaml), {DURATION_S:.0} s, controller at 20 Hz, default accuracy, n = 2, one thread; error against rtol 1e-8 with the plain norm on the same fin:"
        ),
        format!(
            "{:>10} {:>11} {:>8} {:>8} {:>9} {:>13} {:>8} {:>8} {:>8} {:>14} {:>12} {:>12}",
            "damping_s",
            "top_weight",
            "steps",
            "rejects",
            "rhs",
            "steps/update",
            "wall_s",
            "cpu_s",
            "rtf_cpu",
            "late_speed_mm/s",
            "pos_end_mm",
            "hdg_max_rad"
        ),
    ];
    for r in rows {
        let weight = match r.setting.top_mode_weight {
            Some(w) => format!("{w}"),
            None => format!("{CLOSED_LOOP_TOP_MODE_WEIGHT} (dflt)"),
        };
        let (hdg, pos) = match r.error {
            Some((h, p)) => (format!("{h:.2e}"), format!("{:.4}", p * 1e3)),
            None => ("-".into(), "-".into()),
        };
        lines.push(format!(
            "{:>10} {:>11} {:>8} {:>8} {:>9} {:>13.2} {:>8.3} {:>8.3} {:>8.0} {:>14.4} {:>12} {:>12}",
            r.setting.damping_s,
            weight,
            r.steps,
            r.rejected,
            r.rhs,
            r.steps as f64 / r.updates.max(1) as f64,
            r.wall.as_secs_f64(),
            r.cpu.as_secs_f64(),
            DURATION_S / r.cpu.as_secs_f64().max(1e-12),
            r.late_speed_mps * 1e3,
            pos,
            hdg
        ));
    }
    if let Some(r) = rows.first() {
        let cpu = r.cpu.as_secs_f64();
        lines.push(format!(
            "target: {DURATION_S:.0} s of closed loop on the default fin (damping {} s) takes {cpu:.2} s of CPU; issue 12 asks < {TARGET_S:.0} s ({})",
            r.setting.damping_s,
            if cpu < TARGET_S { "met" } else { "not met" }
        ));
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_closed_loop_scenario_loads_with_the_damping_override() {
        let sc = scenario::load_embedded(
            SCENARIO,
            "scenarios/control-ch5.yaml",
            &["model.fin.internal_damping_s=0.002".to_string()],
        )
        .unwrap();
        assert!(sc.file.controller.is_some());
        assert_eq!(sc.model.fin.internal_damping_s, 0.002);
        assert_eq!(sc.file.closed_loop.control_period_s, 0.05);
        assert_eq!(sc.source, "<embedded scenarios/control-ch5.yaml>");
    }
}
