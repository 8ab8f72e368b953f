//! Acceptance of the ch 6 decoupling controller on the seed's printed plant (eq 8.2-8.4).
//!
//! Without limits the sampled controller must reproduce the designed closed loop `Q`
//! (eq 6.17: `2/(s^2 + 2 sqrt 2 s + 2)`, critically damped, 10-90 % rise time 2.37 s), and a
//! heading step must leave the speed where it is. With the limits of ch 6.3 (amplitude 4 V,
//! bias 0.5 V) the responses slow down and the decoupling is only approximate, as the seed
//! reports for fig 6.10-6.11.

mod common;

use common::{assert_below, run_steps};
use ipmc_control::closed_loop::ClosedLoopRecord;
use ipmc_control::controller::LimitsConfig;
use ipmc_control::decoupling::{DecouplingConfig, DecouplingController};
use ipmc_control::metrics::RunMetrics;
use ipmc_control::plant::NamedPlant;

fn run(limits: LimitsConfig, dt_s: f64) -> (ClosedLoopRecord, RunMetrics) {
    let plant = NamedPlant::SeedEq8_2.plant();
    let cfg = DecouplingConfig {
        limits,
        ..DecouplingConfig::for_plant("seed-eq-8.2")
    };
    let mut c = DecouplingController::new(&cfg, &plant, "controller").unwrap();
    run_steps(&plant, &mut c, 20.0, dt_s, 40.0)
}

/// Step response of `2/(s + sqrt 2)^2`: `1 - (1 + sqrt2 t) e^{-sqrt2 t}`.
fn q_step(t: f64) -> f64 {
    let w = 2f64.sqrt();
    1.0 - (1.0 + w * t) * (-w * t).exp()
}

#[test]
fn unconstrained_decoupler_reproduces_q_and_decouples() {
    let (rec, m) = run(LimitsConfig::unlimited(), 0.01);
    // The speed follows 5 mm/s * q_step(t) to within 1 % of the step (Tustin at 100 Hz).
    for s in rec.window(0.0, 20.0) {
        let want = 5e-3 * q_step(s.t_s);
        assert!(
            (s.measurement.speed_mps - want).abs() < 0.01 * 5e-3,
            "t = {}: {} vs {}",
            s.t_s,
            s.measurement.speed_mps,
            want
        );
    }
    let st = &m.speed.steps[0];
    assert!(
        (st.rise_time_s.unwrap() - 2.37).abs() < 0.05,
        "rise {:?}",
        st.rise_time_s
    );
    assert!(st.overshoot_percent < 0.5);
    // A 10 degree heading step at 20 s moves the speed by less than 0.5 % of 5 mm/s.
    let dev = m.speed_deviation_after_heading_steps_mps[0].1;
    assert!(dev < 0.005 * 5e-3, "coupling {dev} m/s");
    // And the heading follows q too.
    for s in rec.window(20.0, 40.0) {
        let want = 10f64.to_radians() * q_step(s.t_s - 20.0);
        assert!(
            (s.measurement.heading_rad - want).abs() < 0.01 * 10f64.to_radians(),
            "t = {}",
            s.t_s
        );
    }
}

#[test]
fn limited_decoupler_tracks_with_bounded_coupling() {
    let (_rec, m) = run(LimitsConfig::decoupling_default(), 0.02);
    // Both channels still settle to the command (integral action, anti-windup).
    assert_below(
        "speed steady error %",
        m.speed.steps[0].steady_error_percent,
        0.5,
    );
    assert_below(
        "heading steady error %",
        m.heading.steps[0].steady_error_percent,
        0.5,
    );
    assert!(m.speed.saturation_time_s > 0.5 && m.heading.saturation_time_s > 0.5);
    // The heading step now saturates the bias, so the coupling is visible but stays below
    // 10 % of the speed command (the P law of ch 5 moves the speed by 24 %).
    let dev = m.speed_deviation_after_heading_steps_mps[0].1;
    assert!(dev < 0.1 * 5e-3, "coupling {dev} m/s");
    assert_below(
        "speed overshoot %",
        m.speed.steps[0].overshoot_percent,
        15.0,
    );
}
