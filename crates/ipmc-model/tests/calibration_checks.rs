//! The calibration checked on seed numbers it was not fitted to (issue 11).
//!
//! ipmc fits one factor, `K_u x 0.0567` (`params::K_U_CALIBRATION`), to the three steady
//! speeds at 2.5, 3.5 and 4 V (`vehicle_fidelity.rs` checks that fit). Everything here was
//! not seen by the fit: eq 5.3's map at the other amplitudes of its 1-4.36 V range, the
//! rise of eq 6.1 (63 % after 8.24 s, poles 5.76 and 2.135 s) and eq 6.2 (5.0 s), and the
//! heading of eq 6.5. Each check prints the model, the seed and the misfit, and asserts the
//! misfit measured when this file was written (docs/model.md, "Calibration"), so that a
//! change of the physics that moves a check is seen; the bands are the misfit, not a claim
//! of agreement.

use std::sync::Arc;

use ipmc_model::effects::{BuildContext, EffectConfig, HeadDragLaw};
use ipmc_model::input::ScheduleSegment;
use ipmc_model::solver::SolverOptions;
use ipmc_model::{sim, InputConfig, ModelConfig};

fn solver() -> SolverOptions {
    SolverOptions {
        rtol: 1e-5,
        ..SolverOptions::default()
    }
}

/// Samples at 10 Hz of a run of the default vehicle under `input`.
fn run(input: InputConfig, duration_s: f64) -> Vec<ipmc_model::Sample> {
    sim::run(
        &ModelConfig::default(),
        vec![],
        &solver(),
        Arc::new(input),
        duration_s,
        10.0,
        &mut |_| {},
    )
    .unwrap()
    .samples
}

/// Net forward speed over the last 10 s and the time to 63 % of it (1 s windows, centred).
fn speed_and_rise(amplitude_v: f64) -> (f64, f64) {
    speed_and_rise_with(amplitude_v, vec![])
}

/// [`speed_and_rise`] with catalog effects added to the default vehicle.
fn speed_and_rise_with(amplitude_v: f64, effects: Vec<EffectConfig>) -> (f64, f64) {
    let model = ModelConfig::default();
    let ctx = BuildContext {
        model: &model,
        horizon_s: 60.0,
    };
    let effects = effects.iter().map(|e| e.build(&ctx).unwrap()).collect();
    let s = sim::run(
        &model,
        effects,
        &solver(),
        Arc::new(InputConfig::sine(amplitude_v, 0.0, 2.0)),
        60.0,
        10.0,
        &mut |_| {},
    )
    .unwrap()
    .samples;
    let w = 10;
    let v: Vec<(f64, f64)> = (w..s.len())
        .map(|k| {
            let d = ((s[k].x_m - s[k - w].x_m).powi(2) + (s[k].y_m - s[k - w].y_m).powi(2)).sqrt();
            (s[k].t_s - 0.5, d)
        })
        .collect();
    let tail: Vec<f64> = v.iter().filter(|p| p.0 > 49.5).map(|p| p.1).collect();
    let vss = tail.iter().sum::<f64>() / tail.len() as f64;
    let t63 = v.iter().find(|p| p.1 >= 0.632 * vss).map(|p| p.0).unwrap();
    (vss, t63)
}

/// Eq 5.3: the amplitude for a steady speed (valid 1.86e-3 to 10.6e-3 m/s).
fn eq_5_3(v: f64) -> f64 {
    1.4718e6 * v.powi(3) - 3.396e4 * v * v + 6.09e2 * v - 0.037
}

/// Eq 5.3 inverted: the seed's speed at amplitude `a` (bisection; eq 5.3 is increasing
/// over its range).
fn seed_speed(a: f64) -> f64 {
    let (mut lo, mut hi) = (1.0e-3, 11.0e-3);
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if eq_5_3(m) < a {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn eq_5_3_map_away_from_the_fitted_points() {
    // (amplitude, band of the model's speed against eq 5.3, relative): the misfit measured
    // on the undamped default with K_u x 0.0567 (-72, -33, -6, +26 %) +- 5 points.
    for (a, band) in [
        (1.0, (-0.77, -0.67)),
        (2.0, (-0.38, -0.28)),
        (3.0, (-0.11, -0.01)),
        (4.36, (0.21, 0.31)),
    ] {
        let (v, _) = speed_and_rise(a);
        let seed = seed_speed(a);
        let misfit = v / seed - 1.0;
        println!(
            "eq 5.3 check, A = {a} V: model {:.2} mm/s, seed {:.2} mm/s, misfit {:+.0} %",
            v * 1e3,
            seed * 1e3,
            misfit * 100.0
        );
        assert!(
            misfit > band.0 && misfit < band.1,
            "A = {a} V: misfit {misfit:+.3} outside the documented {band:?}"
        );
    }
}

/// The seed's rise times used below, from its transfer functions: the time constants of
/// `a2 s^2 + a1 s + 1` and the time the unit step response of `1/((t1 s + 1)(t2 s + 1))`
/// reaches 63.2 % (bisection on the closed form).
fn poles_and_t63(a2: f64, a1: f64) -> (f64, f64, f64) {
    let d = (a1 * a1 - 4.0 * a2).sqrt();
    let (t1, t2) = ((a1 + d) / 2.0, (a1 - d) / 2.0);
    let step = |t: f64| 1.0 - (t1 * (-t / t1).exp() - t2 * (-t / t2).exp()) / (t1 - t2);
    let (mut lo, mut hi) = (0.0, 100.0);
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if step(m) < 1.0 - (-1.0f64).exp() {
            lo = m;
        } else {
            hi = m;
        }
    }
    (t1, t2, 0.5 * (lo + hi))
}

#[test]
fn seed_rise_times_follow_from_eq_6_1_and_6_2() {
    // Eq 6.1: 12.3 s^2 + 7.8955 s + 1, time constants 5.76 s and 2.14 s, 63 % after 8.24 s
    // (the 8.2 s). Eq 6.2: 0.005 s^2 + 5.03 s + 1,
    // one dominant time constant of 5.03 s (the other is 1 ms), 63 % after 5.0 s.
    let (t1, t2, t63) = poles_and_t63(12.3, 7.8955);
    assert!(
        (t1 - 5.76).abs() < 0.005 && (t2 - 2.135).abs() < 0.005,
        "{t1} {t2}"
    );
    assert!((t63 - 8.236).abs() < 0.001, "{t63}");
    let (t1, t2, t63) = poles_and_t63(0.005, 5.03);
    assert!((t1 - 5.029).abs() < 0.001 && t2 < 1.1e-3, "{t1} {t2}");
    assert!((t63 - 5.03).abs() < 0.005, "{t63}");
}

#[test]
fn rise_of_eq_6_1_and_6_2() {
    // Eq 6.1 (2.5 V): 63 % after 8.24 s (poles 5.76 s and 2.14 s); eq 6.2 (3.5 V): 5.03 s.
    // Measured ratios 1.65 and 2.01.
    for (a, (a2, a1), band) in [
        (2.5, (12.3, 7.8955), (1.5, 1.8)),
        (3.5, (0.005, 5.03), (1.8, 2.2)),
    ] {
        let seed_t63 = poles_and_t63(a2, a1).2;
        let (_, t63) = speed_and_rise(a);
        let ratio = t63 / seed_t63;
        println!(
            "rise check, A = {a} V: model t63 {t63:.1} s, seed {seed_t63:.2} s, ratio {ratio:.2}"
        );
        assert!(
            ratio > band.0 && ratio < band.1,
            "A = {a} V: t63 ratio {ratio:.2} outside the documented {band:?}"
        );
    }
}

/// The heading (rad) at A = 3 V, 2 Hz, with the bias stepped to `bias_v` at t = 10 s, over
/// `duration_s` (eq 6.5's experiment).
fn heading_after_bias_step(bias_v: f64, duration_s: f64) -> Vec<f64> {
    let seg = |t_s, bias_v| ScheduleSegment {
        t_s,
        amplitude_v: 3.0,
        bias_v,
        frequency_hz: 2.0,
    };
    run(
        InputConfig::Schedule {
            segments: vec![seg(0.0, 0.0), seg(10.0, bias_v)],
            limit_v: 5.0,
        },
        duration_s,
    )
    .iter()
    .map(|s| s.heading_rad)
    .collect()
}

#[test]
fn heading_of_eq_6_5() {
    // A = 3 V with a bias step at t = 10 s; heading change against the unbiased run.
    let heading = |bias_v: f64| heading_after_bias_step(bias_v, 40.0);
    let base = heading(0.0);
    let one = heading(1.0);
    let d = |k: usize| one[k] - base[k];
    // Eq 6.5's step response 10 s after the step: 0.375 rad per volt.
    let at_20 = d(200);
    // The steady ramp after the quick turn, deg/s per volt, from 20 s to 30 s after the
    // step (`heading_ramp_by_window`: it rises through 0.13 over 10-20 s and is 0.167 from
    // 30 s on; eq 6.5 itself settles, 0.009 over 20-30 s).
    let ramp = (d(400) - d(300)).to_degrees() / 10.0;
    println!(
        "eq 6.5 check, 1 V: {at_20:.3} rad 10 s after the step (eq 6.5: 0.375), ratio {:.2}; \
         ramp {ramp:.3} deg/s per volt 20-30 s after the step",
        at_20 / 0.375
    );
    // Measured 0.210 rad (ratio 0.56) and 0.162 deg/s per volt.
    assert!((0.50..0.62).contains(&(at_20 / 0.375)), "{at_20}");
    assert!((0.15..0.18).contains(&ramp), "{ramp}");
}

/// The `head_drag_law` entry with `fraction: 1` (a speed-independent `C_dh` of 0.097, eq
/// 4.20's value at 10 mm/s) against eq 5.3 at the fitted and the checked amplitudes, with
/// the same `K_u` calibration (not refitted): it flattens the map toward the seed's (speed
/// ratio 4 V / 2.5 V: 1.96 against eq 4.20's 2.63 and the seed's 1.78), but not at 1 V.
#[test]
fn head_drag_law_flattens_the_speed_map() {
    let constant = EffectConfig::HeadDragLaw(HeadDragLaw::default());
    let mut ratio = Vec::new();
    // (amplitude, measured misfit band with the constant coefficient): -69 %, +3 %, +13 %
    // (eq 4.20: -72 %, -19 %, +19 %; before issue 11 turned the fin's damping off and
    // refitted K_u: -69 %, +2 %, +12 % and -73 %, -20 %, +18 %).
    for (a, band) in [
        (1.0, (-0.75, -0.62)),
        (2.5, (-0.04, 0.08)),
        (4.0, (0.07, 0.17)),
    ] {
        let (base, _) = speed_and_rise(a);
        let (v, _) = speed_and_rise_with(a, vec![constant.clone()]);
        let seed = seed_speed(a);
        println!(
            "A = {a} V: eq 4.20 {:.2} mm/s, constant C_dh {:.2} mm/s, seed {:.2} mm/s \
             (misfit {:+.0} % -> {:+.0} %)",
            base * 1e3,
            v * 1e3,
            seed * 1e3,
            (base / seed - 1.0) * 100.0,
            (v / seed - 1.0) * 100.0
        );
        let misfit = v / seed - 1.0;
        assert!(
            misfit > band.0 && misfit < band.1,
            "A = {a} V: {misfit:+.3}"
        );
        ratio.push((base, v));
    }
    let (r_base, r_const) = (ratio[2].0 / ratio[1].0, ratio[2].1 / ratio[1].1);
    println!("speed ratio 4 V / 2.5 V: eq 4.20 {r_base:.2}, constant {r_const:.2}, seed 1.78");
    // Measured 1.96 against 2.63 (1.95 against 2.61 with the former fin damping).
    assert!(r_const > 1.85 && r_const < 2.05 && r_base > 2.5);
}

/// The heading's ramp after a bias step, per volt, over several windows and two biases:
/// which definition gives which number (docs/model.md, "Remaining misfit", the heading).
/// A = 3 V, the bias stepped at 10 s, 70 s runs, the heading against the unbiased run.
/// `cargo test --release -p ipmc-model --test calibration_checks -- --ignored --nocapture ramp`.
#[test]
#[ignore]
fn heading_ramp_by_window() {
    let heading = |bias_v: f64| heading_after_bias_step(bias_v, 70.0);
    let base = heading(0.0);
    for bias_v in [0.5, 1.0] {
        let h = heading(bias_v);
        // 1 s means (a stroke-average of two strokes) at `t` s after the step.
        let mean_at = |t: f64| {
            let k = ((10.0 + t) * 10.0).round() as usize;
            (k - 5..k + 5).map(|i| h[i] - base[i]).sum::<f64>() / 10.0
        };
        let mut line = format!(
            "bias {bias_v} V: heading at 10 s {:.3} rad/V;",
            mean_at(10.0) / bias_v
        );
        for (t0, t1) in [
            (2.0, 10.0),
            (5.0, 15.0),
            (10.0, 20.0),
            (20.0, 30.0),
            (30.0, 50.0),
            (10.0, 50.0),
            (50.0, 59.0),
        ] {
            let ramp = (mean_at(t1) - mean_at(t0)).to_degrees() / (t1 - t0) / bias_v;
            line += &format!(" {t0}-{t1} s {ramp:.3}");
        }
        println!("{line} deg/s per volt");
    }
}
