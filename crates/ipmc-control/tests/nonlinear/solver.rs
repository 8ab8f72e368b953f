//! The closed loop's error norm (issue 12): what the controller updates cost the solver.

use super::*;

/// Steps and the head's final position and heading history of the ch 5 proportional loop
/// over `duration_s` with `solver`.
fn ch5_loop_at(solver: &SolverOptions, duration_s: f64) -> (usize, [f64; 2], Vec<f64>) {
    let model = ModelConfig::default();
    let sim = Simulator::new(&model, vec![], solver, SimVehicle::rest_drive(5.0)).unwrap();
    let mut vehicle = SimVehicle::new(sim, 5.0);
    let cl = ClosedLoopConfig::default();
    let rec = run_step_references(&mut vehicle, "kind: proportional", &cl, duration_s);
    let y = vehicle.simulator().state();
    let headings = rec
        .samples
        .iter()
        .map(|s| s.measurement.heading_rad)
        .collect();
    (vehicle.simulator().stats().steps, [y[0], y[1]], headings)
}

/// Issue 12: every controller update's voltage jump rang the fin's top modes and the
/// plain error norm resolved that ringing to `rtol` (32 steps per 50 ms update on the
/// undamped fin). The closed loop now weighs the modes above 50 Hz by 0.01
/// (`docs/solver-closed-loop.md`); measured over 30 s at the default accuracy: 3 423
/// steps against 19 176 with the plain norm, and 0.0027 mm (final position) and 3.7e-5 rad
/// (largest heading difference at the updates) from the tight settings (rtol 1e-6, plain
/// norm); the bounds leave a factor of 2.2 on the steps, 2.7 on the heading and 18 on the
/// position.
#[test]
fn closed_loop_updates_no_longer_resolve_the_top_modes_ringing() {
    let duration_s = 30.0;
    let (weighted, xy_w, h_w) = ch5_loop_at(&SolverOptions::default(), duration_s);
    let plain_opts = SolverOptions {
        top_mode_weight: Some(1.0),
        ..SolverOptions::default()
    };
    let (plain, _, _) = ch5_loop_at(&plain_opts, duration_s);
    let (_, xy_t, h_t) = ch5_loop_at(&SolverOptions::tight(), duration_s);
    let pos_mm = (xy_w[0] - xy_t[0]).hypot(xy_w[1] - xy_t[1]) * 1e3;
    let hdg = h_w
        .iter()
        .zip(&h_t)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("steps {weighted} weighted, {plain} plain; {pos_mm:.4} mm, {hdg:.2e} rad from tight");
    assert!(
        (weighted as f64) < 0.4 * plain as f64,
        "{weighted} vs {plain} steps"
    );
    assert!(
        pos_mm < 0.05,
        "final position {pos_mm} mm from the tight run"
    );
    assert!(hdg < 1e-4, "heading {hdg} rad from the tight run");
}
