//! Acceptance of the ch 5 speed and yaw laws on the seed's printed linear plant (eq 8.2-8.4).
//!
//! The seed reports (ch 5.2, on its nonlinear model) that the speed reaches the command
//! within 6 s with a steady error under 0.6 %. On the linear plant the same gains give a
//! closed loop `12.3 s^2 + 7.8955 s + 3.39` (natural frequency 0.53 rad/s, damping 0.61):
//! tolerances here are a 10-90 % rise time under 6 s and a steady error under 1 %.

mod common;

use common::{assert_below, run_steps};
use ipmc_control::plant::NamedPlant;
use ipmc_control::speed_yaw::{PiConfig, ProportionalConfig, SpeedYawController};

#[test]
fn proportional_reaches_commanded_speed_within_6_s_with_small_error() {
    let plant = NamedPlant::SeedEq8_2.plant();
    let mut c = SpeedYawController::new(
        (&ProportionalConfig::default()).into(),
        "proportional",
        "controller",
    )
    .unwrap();
    let (rec, m) = run_steps(&plant, &mut c, 30.0, 0.02, 60.0);
    let st = &m.speed.steps[0];
    assert!(
        st.rise_time_s.unwrap() < 6.0,
        "rise time {:?}",
        st.rise_time_s
    );
    assert!(
        st.steady_error_percent < 1.0,
        "steady error {} %",
        st.steady_error_percent
    );
    // Closed-form steady state of the linear loop: v = (K G r + G A_ss)/(1 + K G) = 5.0291 mm/s.
    let v_end = rec.samples.last().unwrap().measurement.speed_mps;
    let k = 1100.0 * 0.002176;
    let expected = (k * 5e-3 + 0.002176 * 2.342975) / (1.0 + k);
    assert!(
        (v_end - expected).abs() < 2e-6,
        "v_end {v_end} expected {expected}"
    );
    // The heading reaches the step with the P-law's steady error 1/(1 + 50 G22(0)) = 4.77 %.
    let h = &m.heading.steps[0];
    let g22 = 0.03278 / 0.08212;
    assert!(
        (h.steady_error_percent - 100.0 / (1.0 + 50.0 * g22)).abs() < 0.3,
        "heading error {} %",
        h.steady_error_percent
    );
}

#[test]
fn pi_variant_removes_the_steady_error() {
    let plant = NamedPlant::SeedEq8_2.plant();
    let mut c = SpeedYawController::new((&PiConfig::default()).into(), "pi", "controller").unwrap();
    let (_rec, m) = run_steps(&plant, &mut c, 30.0, 0.02, 80.0);
    assert_below(
        "speed steady error %",
        m.speed.steps[0].steady_error_percent,
        0.1,
    );
    assert_below(
        "speed overshoot %",
        m.speed.steps[0].overshoot_percent,
        15.0,
    );
    assert_below(
        "heading steady error %",
        m.heading.steps[0].steady_error_percent,
        0.1,
    );
}
