//! `pwm_drive` against the exact quantized staircase (issue 11): the 8-bit firmware at the
//! ATmega's 490 Hz carrier, a new code every carrier period, A = 3 V at 2 Hz on the
//! tethered vehicle. The reference integrates each carrier period with its constant
//! level (the integrator restarted at every one of the jumps); `pwm_drive` hands the
//! integrator the staircase's smooth B-spline instead. Both must move the vehicle by the
//! same amount from the clean (unquantized) run.
//!
//! The 60 s comparison of the issue is `#[ignore]`d (about a minute):
//! `cargo test --release -p ipmc-model --test pwm_drive -- --ignored`.

use std::sync::Arc;

use ipmc_model::effects::{Effect, PwmDrive, PwmSource};
use ipmc_model::input::ConstantVoltages;
use ipmc_model::sim::Simulator;
use ipmc_model::solver::SolverOptions;
use ipmc_model::{InputConfig, ModelConfig, VoltageSource};

/// The firmware: a new code every period of a 490 Hz carrier. At exactly 490 Hz a
/// 2 Hz sine is 245 samples long, so its quantization error repeats every drive period
/// and adds coherently (a steady turn); at the ATmega's 490.196 Hz the pattern slides
/// and the turn stays a transient ten times smaller.
const CARRIER_HZ: f64 = 490.0;

fn firmware() -> PwmDrive {
    PwmDrive {
        update_rate_hz: CARRIER_HZ,
        carrier_hz: CARRIER_HZ,
        ..PwmDrive::default()
    }
}

fn command() -> Arc<dyn VoltageSource> {
    Arc::new(InputConfig::sine(3.0, 0.0, 2.0))
}

/// Final position (m) and heading (rad) after `duration_s` under `input`.
fn pose(input: Arc<dyn VoltageSource>, duration_s: f64) -> ([f64; 2], f64, u64) {
    let mut sim = Simulator::new(
        &ModelConfig::default(),
        vec![],
        &SolverOptions::default(),
        input,
    )
    .unwrap();
    sim.advance_to(duration_s).unwrap();
    let s = sim.sample();
    ([s.x_m, s.y_m], s.heading_rad, sim.stats().steps as u64)
}

/// The exact staircase: one constant level per carrier period.
fn staircase_pose(duration_s: f64) -> ([f64; 2], f64, u64) {
    let src = PwmSource {
        pwm: firmware(),
        inner: command(),
    };
    let level = |j: i64| {
        let mut v = [0.0; 2];
        src.staircase_level(j, &mut v);
        Arc::new(ConstantVoltages(v.to_vec())) as Arc<dyn VoltageSource>
    };
    let mut sim = Simulator::new(
        &ModelConfig::default(),
        vec![],
        &SolverOptions::default(),
        level(0),
    )
    .unwrap();
    let periods = (duration_s * CARRIER_HZ).ceil() as i64;
    for j in 0..periods {
        if j > 0 {
            sim.set_input(level(j));
        }
        let end = ((j + 1) as f64 / CARRIER_HZ).min(duration_s);
        sim.advance_to(end).unwrap();
    }
    let s = sim.sample();
    ([s.x_m, s.y_m], s.heading_rad, sim.stats().steps as u64)
}

/// Distance (mm) and heading difference (mrad) between two poses.
fn gap(a: &([f64; 2], f64), b: &([f64; 2], f64)) -> (f64, f64) {
    let d = ((a.0[0] - b.0[0]).powi(2) + (a.0[1] - b.0[1]).powi(2)).sqrt();
    (1e3 * d, 1e3 * (a.1 - b.1).abs())
}

/// Returns (staircase from clean, pwm_drive from clean, pwm_drive from staircase), each
/// as (mm, mrad), and the step counts of the clean and the `pwm_drive` run.
fn compare(duration_s: f64) -> [(f64, f64); 3] {
    let clean = pose(command(), duration_s);
    let pwm = pose(firmware().wrap_source(command()), duration_s);
    let exact = staircase_pose(duration_s);
    let steps = (clean.2, pwm.2, exact.2);
    let exact = (exact.0, exact.1);
    let (clean, pwm) = ((clean.0, clean.1), (pwm.0, pwm.1));
    let r = [gap(&exact, &clean), gap(&pwm, &clean), gap(&pwm, &exact)];
    eprintln!(
        "{duration_s} s: staircase - clean {:.3} mm {:.2} mrad; pwm_drive - clean {:.3} mm \
         {:.2} mrad; pwm_drive - staircase {:.4} mm {:.3} mrad; steps clean {} pwm_drive {} \
         staircase {}",
        r[0].0, r[0].1, r[1].0, r[1].1, r[2].0, r[2].1, steps.0, steps.1, steps.2
    );
    r
}

#[test]
fn pwm_drive_keeps_the_8_bit_quantization_at_the_490_hz_carrier() {
    let [exact, pwm, diff] = compare(10.0);
    // The quantization turns the vehicle measurably (0.70 mrad in 10 s), and pwm_drive
    // reproduces it; the positions agree to 10 micrometres (the solver's own noise at
    // rtol 1e-6 is of that order).
    assert!(exact.1 > 0.2, "{exact:?}");
    assert!(diff.1 < 0.1 * exact.1, "{diff:?} vs {exact:?}");
    assert!(diff.0 < 0.01, "{diff:?} vs {exact:?}");
    assert!(pwm.1 > 0.5 * exact.1);
}

#[test]
#[ignore = "60 s runs with 29 400 restarts, about a minute"]
fn pwm_drive_matches_the_exact_staircase_over_60_s() {
    let [exact, _pwm, diff] = compare(60.0);
    // The issue measured 0.69 mm and 3.5 mrad with a staircase whose sampling is not
    // stated; sampled at every carrier edge from a 6 V bridge it is 0.94 mm and 4.6 mrad
    // (measured), the same coherent drift. pwm_drive: within 0.06 mm and 0.001 mrad.
    assert!(exact.0 > 0.5 && exact.1 > 3.0, "{exact:?}");
    assert!(
        diff.0 < 0.1 * exact.0 && diff.1 < 0.01 * exact.1,
        "{diff:?}"
    );
}
