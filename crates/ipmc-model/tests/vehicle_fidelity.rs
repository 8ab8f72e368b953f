//! The vehicle of ch 4 against the seed's own reported numbers (tolerances stated per test).
//!
//! The seed reports steady speeds of 5.4, 8.3 and 9.7 mm/s at 2.5, 3.5 and 4 V (eq 5.3 and
//! eq 6.1/6.2 agree on them), a rise time constant of about 5 s (eq 6.1, 6.2), and a heading
//! response to a bias of the order of eq 6.5. ipmc's model uses Table 4.3's `K_u` with one
//! calibration factor (docs/model.md, "Calibration"); the remaining misfit is stated here
//! as tolerances and in docs/model.md.

use std::sync::Arc;

use ipmc_model::solver::SolverOptions;
use ipmc_model::{sim, InputConfig, ModelConfig};

fn solver() -> SolverOptions {
    SolverOptions {
        rtol: 1e-5,
        ..SolverOptions::default()
    }
}

/// Net forward speed over the last 10 s and the time to reach 63 % of it (1 s windows).
fn speed_and_rise(amplitude_v: f64, duration_s: f64) -> (f64, f64) {
    let input = Arc::new(InputConfig::sine(amplitude_v, 0.0, 2.0));
    let r = sim::run(
        &ModelConfig::default(),
        vec![],
        &solver(),
        input,
        duration_s,
        10.0,
        &mut |_| {},
    )
    .unwrap();
    let s = &r.samples;
    let w = 10; // one second at 10 Hz: two drive periods
    let v: Vec<(f64, f64)> = (w..s.len())
        .map(|k| {
            let d = ((s[k].x_m - s[k - w].x_m).powi(2) + (s[k].y_m - s[k - w].y_m).powi(2)).sqrt();
            (s[k].t_s - 0.5, d)
        })
        .collect();
    let tail: Vec<f64> = v
        .iter()
        .filter(|p| p.0 > duration_s - 10.5)
        .map(|p| p.1)
        .collect();
    let vss = tail.iter().sum::<f64>() / tail.len() as f64;
    let t63 = v.iter().find(|p| p.1 >= 0.632 * vss).map(|p| p.0).unwrap();
    (vss, t63)
}

/// Eq 5.3: the amplitude needed for a steady speed (valid 1.86e-3 to 10.6e-3 m/s).
fn eq_5_3(v: f64) -> f64 {
    1.4718e6 * v.powi(3) - 3.396e4 * v * v + 6.09e2 * v - 0.037
}

#[test]
fn seed_speed_points_are_self_consistent() {
    // Eq 6.1/6.2's steady gains times the step amplitude, fed to eq 5.3, give back the
    // amplitude within 0.05 V (measured: 0.01 and 0.03 V): the seed's two sources agree.
    for (a, gain) in [(2.5, 0.002176), (3.5, 0.0023827)] {
        let v = a * gain;
        assert!(
            (eq_5_3(v) - a).abs() < 0.05,
            "A = {a}: eq 5.3 gives {}",
            eq_5_3(v)
        );
    }
    assert!((eq_5_3(9.7e-3) - 4.0).abs() < 0.05);
}

#[test]
fn steady_speed_map_matches_the_seed_within_25_percent() {
    let seed = [(2.5, 5.4e-3), (3.5, 8.3e-3), (4.0, 9.7e-3)];
    let mut speeds = Vec::new();
    for (a, v_seed) in seed {
        let (v, t63) = speed_and_rise(a, 60.0);
        let err = (v - v_seed) / v_seed;
        println!(
            "A = {a} V: {:.2} mm/s (seed {:.2}), error {:+.0} %, t63 {t63:.1} s",
            v * 1e3,
            v_seed * 1e3,
            err * 100.0
        );
        // The calibrated model is within 25 % at each point (measured: -19 %, +7 %, +19 %).
        assert!(
            err.abs() < 0.25,
            "A = {a} V: {v} m/s vs the seed's {v_seed}"
        );
        speeds.push((v, t63));
    }
    // Monotonic in amplitude.
    assert!(speeds[0].0 < speeds[1].0 && speeds[1].0 < speeds[2].0);
    // Known misfit, stated: the model's map is steeper than the seed's (speed ratio 4 V /
    // 2.5 V: seed 1.80, model about 2.6) and its rise is slower (seed's time constant about
    // 5 s; model 8-15 s to 63 %, which includes the 1.5 s electrical lag).
    let ratio = speeds[2].0 / speeds[0].0;
    assert!((1.5..3.0).contains(&ratio), "speed ratio {ratio}");
    for (_, t63) in &speeds {
        assert!((3.0..16.0).contains(t63), "t63 = {t63} s");
    }
}

#[test]
fn biased_sine_turns_the_vehicle_like_eq_6_5() {
    // A = 3 V with a bias step at t = 10 s (ch 6.1.3), compared with the unbiased run.
    let run = |bias_v: f64| -> Vec<f64> {
        let input = Arc::new(InputConfig::bias_step(0.0, 10.0, 3.0, bias_v, 2.0));
        let r = sim::run(
            &ModelConfig::default(),
            vec![],
            &solver(),
            input,
            30.0,
            10.0,
            &mut |_| {},
        )
        .unwrap();
        r.samples.iter().map(|s| s.heading_rad).collect()
    };
    let base = run(0.0);
    let half = run(0.5);
    let one = run(1.0);
    // Eq 6.5's step response 10 s after the step: 0.375 rad per volt (its zero nearly
    // cancels one pole, leaving tau = 3.65 s and a DC gain of 0.40 rad/V).
    let k = 200; // t = 20 s
    let d_half = half[k] - base[k];
    let d_one = one[k] - base[k];
    println!("heading change 10 s after the bias step: {d_half:.3} rad (0.5 V), {d_one:.3} rad (1 V); eq 6.5: 0.187, 0.375");
    // A positive bias turns the vehicle counterclockwise, as eq 6.5's positive gain says.
    assert!(d_half > 0.0 && d_one > 0.0);
    // Of the order of eq 6.5: within a factor 3 (measured: about 0.56 of it).
    for (d, g) in [(d_half, 0.187), (d_one, 0.375)] {
        assert!(d > g / 3.0 && d < 3.0 * g, "{d} rad vs eq 6.5's {g}");
    }
    // Linear in the bias within 15 %, as the linear model assumes.
    assert!((d_one / d_half - 2.0).abs() < 0.3, "{d_one} / {d_half}");
}
