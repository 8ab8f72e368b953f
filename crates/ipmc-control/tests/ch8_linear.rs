//! Acceptance of the ch 8 MRAC on linear plants.
//!
//! Fig 8.1 was simulated on the plant that the printed realization eq 8.6 encodes
//! (`seed-eq-8.6`: eq 6.1's gain over eq 6.2's poles, with eq 8.3-8.4): there the seed's
//! `Gamma_1 = I`, `Gamma_2 = 0.5 I`, `Theta(0) = 0` give "tracking error close to zero after
//! 2 s" and "no influence of the change in heading on the speed". Tolerances below: speed
//! within 1 % of the 5 mm/s command of the reference model from 3 s to the heading step and
//! from 5 s after it on, heading within 0.1 degree of its model there, and the 10 degree
//! heading step at 20 s moving the speed by less than 2 % (measured: 1.6 %).
//!
//! The adaptation runs at 1 kHz: the seed's gains in mm/s and degrees make the adaptation loop
//! oscillate near `sqrt(gamma |B_o| |xi|^2)`, about 180 rad/s for the speed row, so a 5 ms
//! sample already destabilizes it (docs/control.md).

mod common;

use common::{assert_below, run_steps, V_REF};
use ipmc_control::closed_loop::{run_linear, ClosedLoopRecord, LinearRunOptions};
use ipmc_control::controller::LimitsConfig;
use ipmc_control::metrics::RunMetrics;
use ipmc_control::mrac::{MracConfig, MracController};
use ipmc_control::plant::{LinearPlant, NamedPlant};
use ipmc_control::reference::ReferenceSchedule;

fn run(plant: &LinearPlant, cfg: &MracConfig, duration_s: f64) -> (ClosedLoopRecord, RunMetrics) {
    let mut c = MracController::new(cfg, plant, "controller").unwrap();
    run_steps(plant, &mut c, 20.0, 1e-3, duration_s)
}

fn max_model_errors(rec: &ClosedLoopRecord, t0: f64, t1: f64) -> (f64, f64) {
    let mut ev: f64 = 0.0;
    let mut eh: f64 = 0.0;
    for s in rec.window(t0, t1) {
        ev = ev
            .max((s.measurement.speed_mps - s.telemetry.model_speed_mps.unwrap_or(f64::NAN)).abs());
        eh = eh.max(
            (s.measurement.heading_rad - s.telemetry.model_heading_rad.unwrap_or(f64::NAN)).abs(),
        );
    }
    (ev, eh.to_degrees())
}

#[test]
fn mrac_reproduces_fig_8_1() {
    let plant = NamedPlant::SeedEq8_6.plant();
    let cfg = MracConfig {
        limits: LimitsConfig::unlimited(),
        ..MracConfig::for_plant("seed-eq-8.6")
    };
    let (rec, m) = run(&plant, &cfg, 40.0);
    for (t0, t1) in [(3.0, 20.0), (25.0, 40.0)] {
        let (ev, eh) = max_model_errors(&rec, t0, t1);
        assert!(
            ev < 0.01 * V_REF,
            "speed error to the model {ev} m/s in [{t0}, {t1})"
        );
        assert!(
            eh < 0.1,
            "heading error to the model {eh} deg in [{t0}, {t1})"
        );
    }
    // No overshoot (fig 8.1) and zero steady error to the command.
    assert_below("speed overshoot %", m.speed.steps[0].overshoot_percent, 2.0);
    assert!(m.speed.steps[0].steady_error_percent < 0.05);
    assert!(m.heading.steps[0].steady_error_percent < 0.05);
    // The heading step does not disturb the speed.
    let dev = m.speed_deviation_after_heading_steps_mps[0].1;
    assert!(dev < 0.02 * V_REF, "coupling {dev} m/s");
    // The parameter norm settles (fig 8.3): it changes by less than 1 % over the last 10 s.
    let n30 = rec
        .at(30.0)
        .and_then(|s| s.telemetry.parameter_norm)
        .unwrap_or(f64::NAN);
    let n40 = rec
        .at(40.0)
        .and_then(|s| s.telemetry.parameter_norm)
        .unwrap_or(f64::NAN);
    assert!(((n40 - n30) / n40).abs() < 0.01, "||Theta|| {n30} -> {n40}");
}

#[test]
fn mrac_converges_with_plant_gains_off_by_50_percent() {
    let nominal = NamedPlant::SeedEq8_6.plant();
    let cfg = MracConfig {
        limits: LimitsConfig::unlimited(),
        ..MracConfig::for_plant("seed-eq-8.6")
    };
    // Gains of G11, G12, G21, G22 of the true plant relative to the design plant: both
    // directions on both channels, together and crossed (G21 is zero).
    for k in [
        [0.5, 0.5, 1.0, 0.5],
        [1.5, 1.5, 1.0, 1.5],
        [0.5, 1.5, 1.0, 1.5],
        [1.5, 0.5, 1.0, 0.5],
    ] {
        let plant = nominal.with_gains_scaled(k).unwrap();
        // The controller is designed on the nominal plant (signs and structure only).
        let mut c = MracController::new(&cfg, &nominal, "controller").unwrap();
        let r = ReferenceSchedule::speed_and_heading_step(V_REF, 0.0, 10f64.to_radians(), 20.0);
        let rec = run_linear(
            &plant,
            &mut c,
            &r,
            LinearRunOptions {
                dt_s: 1e-3,
                duration_s: 40.0,
            },
        )
        .unwrap();
        let (ev, eh) = max_model_errors(&rec, 6.0, 20.0);
        assert!(
            ev < 0.02 * V_REF && eh < 0.1,
            "gains x{k:?}: speed error {ev}, heading error {eh} deg"
        );
        let (ev, eh) = max_model_errors(&rec, 30.0, 40.0);
        assert!(
            ev < 0.01 * V_REF && eh < 0.05,
            "gains x{k:?}: late speed error {ev}, heading error {eh} deg"
        );
    }
}

#[test]
fn mrac_with_voltage_limits_still_converges() {
    let plant = NamedPlant::SeedEq8_6.plant();
    let (rec, m) = run(&plant, &MracConfig::for_plant("seed-eq-8.6"), 40.0);
    assert!(
        m.speed.saturation_time_s > 0.5,
        "the 5 V limit should act in the transient"
    );
    for (t0, t1) in [(10.0, 20.0), (25.0, 40.0)] {
        let (ev, eh) = max_model_errors(&rec, t0, t1);
        assert!(
            ev < 0.01 * V_REF && eh < 0.1,
            "speed error {ev}, heading error {eh} deg in [{t0}, {t1})"
        );
    }
    assert!(m.speed_deviation_after_heading_steps_mps[0].1 < 0.1 * V_REF);
    assert!(rec
        .samples
        .iter()
        .all(|s| s.command.amplitude_v.abs() + s.command.bias_v.abs() <= 5.0 + 1e-12));
}

#[test]
fn mrac_on_the_slow_printed_plant_with_a_slower_model() {
    // Eq 8.2's G11 (time constants 2.1 s and 5.7 s) needs a slower reference model and
    // slower adaptation to stay inside 5 V: a = lambda = 0.5 rad/s, Gamma / 100.
    let plant = NamedPlant::SeedEq8_2.plant();
    let cfg = MracConfig {
        model_pole_rad_per_s: 0.5,
        filter_pole_rad_per_s: 0.5,
        gamma_speed: 0.01,
        gamma_heading: 0.005,
        ..MracConfig::for_plant("seed-eq-8.2")
    };
    let (rec, m) = run(&plant, &cfg, 80.0);
    assert!(
        m.speed.steps[0].steady_error_percent < 0.1,
        "{}",
        m.speed.steps[0].steady_error_percent
    );
    assert!(m.heading.steps[0].steady_error_percent < 0.1);
    assert!(m.speed.steps[0].overshoot_percent < 35.0);
    let (ev, eh) = max_model_errors(&rec, 60.0, 80.0);
    assert!(
        ev < 0.01 * V_REF && eh < 0.1,
        "speed error {ev}, heading error {eh} deg"
    );
}

#[test]
fn singular_high_frequency_gain_is_refused() {
    // Without G22 the bias moves only the speed: B_o has rank 1.
    let mut cfg = NamedPlant::SeedEq8_2.config();
    cfg.g22 = ipmc_control::plant::TfConfig::zero();
    let plant = LinearPlant::from_config(&cfg, "plant").unwrap();
    let err = MracController::new(&MracConfig::for_plant("x.yaml"), &plant, "controller")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("B_o") && (err.contains("singular") || err.contains("rank")),
        "{err}"
    );
    // Without the bias prefilter the printed plant violates the relative-degree assumption.
    let mrac = MracConfig {
        bias_prefilter_rad_per_s: None,
        ..MracConfig::for_plant("seed-eq-8.2")
    };
    let err = MracController::new(&mrac, &NamedPlant::SeedEq8_2.plant(), "controller")
        .unwrap_err()
        .to_string();
    assert!(err.contains("uniform relative degree 2"), "{err}");
}

#[test]
fn normalized_law_is_stable_at_20_hz_where_the_seed_law_is_not() {
    // Sampled at 20 Hz the seed's law (eq 8.40, Gamma_1 = I, Gamma_2 = 0.5 I) on the eq 8.6
    // plant is unstable: its adaptation loop near 180 rad/s is far beyond the 10 Hz Nyquist
    // rate. Dividing the update by m^2 = 1 + kappa xi^T xi bounds the adaptation speed.
    let plant = NamedPlant::SeedEq8_6.plant();
    let r = ReferenceSchedule::speed_and_heading_step(V_REF, 0.0, 10f64.to_radians(), 20.0);
    let opts = LinearRunOptions {
        dt_s: 0.05,
        duration_s: 40.0,
    };
    let seed = MracConfig {
        limits: LimitsConfig::unlimited(),
        ..MracConfig::for_plant("seed-eq-8.6")
    };
    let mut c = MracController::new(&seed, &plant, "controller").unwrap();
    let outcome = run_linear(&plant, &mut c, &r, opts);
    let diverged = match &outcome {
        Err(e) => {
            println!("seed law at 20 Hz: {e}");
            true
        }
        Ok(rec) => {
            let (ev, eh) = max_model_errors(rec, 30.0, 40.0);
            println!("seed law at 20 Hz: speed error {ev}, heading error {eh} deg");
            !(ev < 0.1 * V_REF && eh < 1.0)
        }
    };
    assert!(diverged, "the unnormalized law should not track at 20 Hz");
    let normalized = MracConfig {
        normalization: 1.0,
        ..seed
    };
    let mut c = MracController::new(&normalized, &plant, "controller").unwrap();
    let long = LinearRunOptions {
        dt_s: 0.05,
        duration_s: 60.0,
    };
    let rec = run_linear(&plant, &mut c, &r, long).unwrap();
    // Measured: 1.4 % and 0.007 degree over 30-40 s, then still shrinking.
    for (t0, t1, tol_v) in [(30.0, 40.0, 0.02), (50.0, 60.0, 0.01)] {
        let (ev, eh) = max_model_errors(&rec, t0, t1);
        println!("normalized law at 20 Hz, {t0}-{t1} s: speed error {ev}, heading error {eh} deg");
        assert!(
            ev < tol_v * V_REF && eh < 0.1,
            "speed error {ev}, heading error {eh} deg over {t0}-{t1} s"
        );
    }
}
