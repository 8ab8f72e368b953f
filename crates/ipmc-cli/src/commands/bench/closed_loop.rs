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
//! cost is that ringing rather than the number of updates.

use std::time::Duration;

use ipmc_control::closed_loop::{self, SimVehicle};
use ipmc_control::reference::ReferenceSchedule;
use ipmc_model::sim::Simulator;

use super::timed;
use crate::scenario;

/// The closed loop benchmarked: ch 5's proportional speed and heading laws.
const SCENARIO: &str = include_str!("../../../../../scenarios/control-ch5.yaml");
/// The simulated duration issue 12 states its closed-loop target for, s.
pub const DURATION_S: f64 = 300.0;
/// Issue 12's target for 300 s of closed loop, s of CPU time on one core.
pub const TARGET_S: f64 = 1.0;

/// One closed-loop run's counts and clocks.
#[derive(Debug, Clone)]
pub struct Row {
    /// The fin's Kelvin-Voigt damping of this run, s (the default model has 0).
    pub damping_s: f64,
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
    /// Mean speed over the last 60 s, m/s (so a cheaper setting can be judged by what it
    /// does to the result).
    pub late_speed_mps: f64,
}

/// Runs the closed loop for [`DURATION_S`] once per fin damping in `damping_s`, on the
/// calling thread; `done()` after each run (a progress bar).
pub fn measure(damping_s: &[f64], done: &mut dyn FnMut()) -> anyhow::Result<Vec<Row>> {
    let mut rows = Vec::new();
    for &d in damping_s {
        let sets = [
            format!("duration_s={DURATION_S}"),
            format!("model.fin.internal_damping_s={d}"),
        ];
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
        let record =
            record.map_err(|e| anyhow::anyhow!("closed loop with fin damping {d} s: {e}"))?;
        let late: Vec<f64> = record
            .window(DURATION_S - 60.0, DURATION_S + 1.0)
            .map(|s| s.measurement.speed_mps)
            .collect();
        let s = vehicle.simulator().stats();
        rows.push(Row {
            damping_s: d,
            steps: s.steps,
            rejected: s.rejected,
            rhs: s.rhs_evals,
            updates: (DURATION_S / sc.file.closed_loop.control_period_s).round() as usize,
            wall,
            cpu: cpu.unwrap_or(wall),
            late_speed_mps: late.iter().sum::<f64>() / late.len().max(1) as f64,
        });
        done();
        if crate::shutdown::requested() {
            break;
        }
    }
    Ok(rows)
}

/// The table of [`measure`]'s rows and the target line (of the first row, the default fin).
pub fn table(rows: &[Row]) -> Vec<String> {
    let mut lines = vec![
        format!(
            "closed loop: ch 5 proportional laws (scenarios/control-ch5.yaml), {DURATION_S:.0} s, controller at 20 Hz, default accuracy, n = 2, one thread:"
        ),
        format!(
            "{:>10} {:>8} {:>8} {:>9} {:>13} {:>8} {:>8} {:>8} {:>14}",
            "damping_s",
            "steps",
            "rejects",
            "rhs",
            "steps/update",
            "wall_s",
            "cpu_s",
            "rtf_cpu",
            "late_speed_mm/s"
        ),
    ];
    for r in rows {
        lines.push(format!(
            "{:>10} {:>8} {:>8} {:>9} {:>13.2} {:>8.3} {:>8.3} {:>8.0} {:>14.4}",
            r.damping_s,
            r.steps,
            r.rejected,
            r.rhs,
            r.steps as f64 / r.updates.max(1) as f64,
            r.wall.as_secs_f64(),
            r.cpu.as_secs_f64(),
            DURATION_S / r.cpu.as_secs_f64().max(1e-12),
            r.late_speed_mps * 1e3
        ));
    }
    if let Some(r) = rows.first() {
        let cpu = r.cpu.as_secs_f64();
        lines.push(format!(
            "target: {DURATION_S:.0} s of closed loop on the default fin (damping {} s) takes {cpu:.2} s of CPU; issue 12 asks < {TARGET_S:.0} s ({})",
            r.damping_s,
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
