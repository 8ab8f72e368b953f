//! The MRAC of ch 8 on the nonlinear vehicle: sampled at 20 Hz, with the fin moment off,
//! over long runs and other rates, and the voltage priority on a weak fin.

use super::*;

/// The MRAC settings for sampled operation on the nonlinear vehicle (docs/control.md,
/// "MRAC on the nonlinear model"): the seed's structure (eq 8.5-8.42, design plant eq 8.2,
/// `Gamma_1 = I`, `Theta(0) = 0`) with the normalized adaptive law, a slower reference model
/// (`a = lambda = 1` rad/s), `Gamma_2 = 0.02 I` (the vehicle's heading moves about 12 degrees
/// per volt of bias, several times eq 6.5's) and a light sigma-modification against the
/// parameter drift that saturation at 5 V causes. The same as scenarios/control-mrac.yaml.
pub(super) const MRAC_SAMPLED: &str = "kind: mrac
plant: seed-eq-8.2
model_pole_rad_per_s: 1
filter_pole_rad_per_s: 1
gamma_speed: 1
gamma_heading: 0.02
normalization: 0.3
sigma: 0.01
";

/// The largest speed error (m/s) and heading error (deg) to the command over `[t0, t1)`.
fn max_errors(rec: &ClosedLoopRecord, t0: f64, t1: f64) -> (f64, f64) {
    rec.window(t0, t1).fold((0.0f64, 0.0f64), |(ev, eh), s| {
        (
            ev.max((s.measurement.speed_mps - s.reference.speed_ref_mps).abs()),
            eh.max(
                (s.measurement.heading_rad - s.reference.heading_ref_rad)
                    .abs()
                    .to_degrees(),
            ),
        )
    })
}

#[test]
fn mrac_tracks_on_the_nonlinear_vehicle_at_20_hz() {
    // Measured (40 s): speed rise 2.45 s, 2 % settling 4.5 s, overshoot 1.4 %; over 30-40 s
    // the mean speed is 0.16 % under 5 mm/s (the sigma-modification's bias) and the heading
    // within 0.16 degree of 10; the heading step moves the speed by 0.08 mm/s (1.6 %).
    let (rec, m) = closed_loop(MRAC_SAMPLED, 40.0);
    let (v, h) = means(&rec, 30.0, 40.0);
    let (ev, eh) = max_errors(&rec, 30.0, 40.0);
    println!(
        "mean speed {:.4} mm/s, heading {h:.3} deg; largest errors {:.4} mm/s, {eh:.3} deg",
        v * 1e3,
        ev * 1e3
    );
    assert!((v - V_REF).abs() < 0.01 * V_REF, "speed {v}");
    assert!(
        ev < 0.02 * V_REF,
        "largest speed error {ev} m/s over 30-40 s"
    );
    assert!(eh < 0.5, "largest heading error {eh} deg over 30-40 s");
    let step = &m.speed.steps[0];
    assert!(
        step.rise_time_s.is_some_and(|t| t < 4.0),
        "{:?}",
        step.rise_time_s
    );
    assert!(step.overshoot_percent < 10.0, "{}", step.overshoot_percent);
    let hstep = &m.heading.steps[0];
    assert!(
        hstep.settling_time_s.is_some_and(|t| t < 15.0),
        "{:?}",
        hstep.settling_time_s
    );
    let coupling = m.speed_deviation_after_heading_steps_mps[0].1;
    assert!(coupling < 0.05 * V_REF, "coupling {coupling} m/s");
    assert!(rec
        .samples
        .iter()
        .all(|s| s.command.amplitude_v + s.command.bias_v.abs() <= 5.0 + 1e-12));
}

#[test]
fn mrac_converges_when_the_fin_moment_is_off() {
    // The vehicle the MRAC drives differs from the nominal one by the moment per volt of the
    // strip (`moment_gain`): x1.5 needs 1.75 V of amplitude for 5 mm/s instead of 2.63 V
    // (the speed gain up by 50 %), x0.8 needs 3.28 V (down by 20 %). A speed gain down by
    // 50 % would need more than the 5 V the fin tolerates for 5 mm/s and a 10 degree turn.
    // Measured over 50-60 s: 4.990 and 4.995 mm/s, 10.12 and 10.06 degrees.
    for factor in [0.8, 1.5] {
        let effects = format!("[{{kind: moment_gain, factor: {factor}}}]");
        let (rec, _m) =
            closed_loop_with(MRAC_SAMPLED, 60.0, &ClosedLoopConfig::default(), &effects);
        let (v, h) = means(&rec, 50.0, 60.0);
        let (ev, eh) = max_errors(&rec, 50.0, 60.0);
        println!(
            "moment x{factor}: mean speed {:.4} mm/s, heading {h:.3} deg; largest errors {:.4} mm/s, {eh:.3} deg",
            v * 1e3,
            ev * 1e3
        );
        assert!(
            (v - V_REF).abs() < 0.01 * V_REF,
            "moment x{factor}: speed {v}"
        );
        assert!(ev < 0.02 * V_REF, "moment x{factor}: speed error {ev}");
        assert!(eh < 0.5, "moment x{factor}: heading error {eh} deg");
    }
}

/// Longer MRAC runs: 120 s (no drift of the parameters), 10 Hz and 50 Hz control rates.
/// `cargo test -p ipmc-control --test nonlinear -- --ignored --nocapture mrac_long`.
#[test]
#[ignore]
fn mrac_long_runs_and_other_rates() {
    for period_s in [0.05, 0.02, 0.1] {
        let cfg = ClosedLoopConfig {
            control_period_s: period_s,
            ..Default::default()
        };
        let (rec, _m) = closed_loop_with(MRAC_SAMPLED, 120.0, &cfg, "[]");
        let (v, h) = means(&rec, 110.0, 120.0);
        let (ev, eh) = max_errors(&rec, 60.0, 120.0);
        // The sigma-modification keeps the parameters bounded: no growth after the
        // transient (it slowly moves them toward a smaller norm that tracks as well).
        let peak = |t0: f64, t1: f64| {
            rec.window(t0, t1)
                .filter_map(|s| s.telemetry.parameter_norm)
                .fold(0.0f64, f64::max)
        };
        println!(
            "period {period_s} s: mean speed {:.4} mm/s, heading {h:.3} deg; largest errors over 60-120 s {:.4} mm/s, {eh:.3} deg; largest ||Theta|| {:.4} over 0-60 s, {:.4} over 60-120 s",
            v * 1e3,
            ev * 1e3,
            peak(0.0, 60.0),
            peak(60.0, 120.0)
        );
        assert!(
            (v - V_REF).abs() < 0.01 * V_REF,
            "period {period_s}: speed {v}"
        );
        assert!(
            ev < 0.02 * V_REF && eh < 0.5,
            "period {period_s}: errors {ev} m/s, {eh} deg"
        );
        assert!(peak(60.0, 120.0) <= peak(0.0, 60.0));
    }
}

#[test]
fn amplitude_priority_keeps_the_speed_of_a_weak_fin() {
    // With x0.6 the moment the fin cannot give 5 mm/s and 10 degrees within the 5 V peak.
    // What holds on all 18 vehicles of `sensitivity_of_the_voltage_priority` (means over
    // 50-60 s; docs/control.md, "Sensitivity to the model"): bias first holds the heading
    // (10.10-10.22 degrees) and leaves the speed short (2.03-3.77 mm/s); amplitude first
    // keeps the speed (4.63-5.86 mm/s, at least 1.04 mm/s faster) and the heading pays
    // (its largest error over 40-60 s is 7.3 degrees or more; it oscillates or stays at
    // 0). At x0.75 the moment sits at the margin where the end state depends on the
    // transient: neither order's outcome holds across the 18 vehicles, so it is not tested.
    let effects = "[{kind: moment_gain, factor: 0.6}]";
    let cfg = ClosedLoopConfig::default();
    let (bias_first, _) = closed_loop_with(MRAC_SAMPLED, 60.0, &cfg, effects);
    let amplitude_first_yaml = format!("{MRAC_SAMPLED}voltage_priority: amplitude\n");
    let (amplitude_first, _) = closed_loop_with(&amplitude_first_yaml, 60.0, &cfg, effects);
    let (v_b, h_b) = means(&bias_first, 50.0, 60.0);
    let (v_a, h_a) = means(&amplitude_first, 50.0, 60.0);
    let (_, eh_a) = max_errors(&amplitude_first, 40.0, 60.0);
    println!(
        "bias first {:.4} mm/s, {h_b:.3} deg; amplitude first {:.4} mm/s, {h_a:.3} deg \
         (largest heading error over 40-60 s {eh_a:.2} deg)",
        v_b * 1e3,
        v_a * 1e3
    );
    assert!(
        v_b < 0.8 * V_REF,
        "bias first now reaches {v_b} m/s: the lock at the limit is gone, update docs/control.md"
    );
    assert!((h_b - 10.0).abs() < 0.5, "bias first: heading {h_b}");
    assert!(
        v_a > 0.9 * V_REF && v_a < 1.2 * V_REF,
        "amplitude first: speed {v_a}"
    );
    assert!(
        v_a - v_b > 0.15 * V_REF,
        "amplitude first {v_a} m/s against bias first {v_b} m/s"
    );
    assert!(
        eh_a > 3.0,
        "amplitude first now holds the heading (largest error {eh_a} deg): update docs/control.md"
    );
    for rec in [&bias_first, &amplitude_first] {
        assert!(rec
            .samples
            .iter()
            .all(|s| s.command.amplitude_v + s.command.bias_v.abs() <= 5.0 + 1e-12));
    }
}
