//! Tests of the alignment and calibration stages on their own, each named after what it
//! guards against. Records are rendered from the proof experiment (30 s, 4 V with +-0.6 V
//! bias steps, 3 fps camera, 0.5 mm noise, 2 % dropped frames) with tuning seeds below
//! 1000 (the randomized validation reports seeds from 1000 on).

use super::align::align;
use super::validate::{proof_experiment, proof_options, render_case, truth_config, Case, Truth};
use super::{
    calibrate, horizon_for, merge_effects, CalibrateOptions, DiagnoseOptions, NoProgress,
    ParameterStatus,
};
use ipmc_model::effects::{EffectConfig, EffectKind};

const DURATION_S: f64 = 30.0;

fn factor(kind: EffectKind, f: f64) -> EffectConfig {
    let mut c = kind.default_config();
    c.set("factor", f);
    c
}

fn record(truth: Vec<EffectConfig>, seed: u64, offset_s: f64) -> super::measure::MeasuredData {
    let exp = proof_experiment(DURATION_S);
    let case = Case {
        label: "stage test".into(),
        truth: Truth::Effects(truth),
        seed,
        offset_s,
    };
    render_case(&exp, &case, DURATION_S).expect("render").0
}

/// Failure (a) of issue 10: a record much slower than the simulation (here the moment per
/// volt at 0.6, the steady speed about half the model's) aligned by raw least squares
/// converged drive periods away from the true offset, and every candidate fit kept that
/// offset. Now the robust offset pins the flapping's phase (within 0.1 s modulo a drive
/// period) and its window holds the truth, so the right model, aligned inside the window,
/// finds the offset within 0.1 s, while the scenario as given cannot wander further than
/// the window.
#[test]
fn failure_a_offset_of_a_much_slower_record_within_a_tenth_of_a_second() {
    let exp = proof_experiment(DURATION_S);
    let opts = proof_options(20.0, 1);
    let period = 1.0 / exp.frequency_hz();
    let truth = vec![factor(EffectKind::MomentGain, 0.6)];
    for (seed, truth_offset) in [(11u64, -0.1), (12, 1.3), (13, -1.2)] {
        let data = record(truth.clone(), seed, truth_offset);
        let horizon = horizon_for(&exp, &data, &opts);
        let tight = exp
            .simulate(&[], &opts.check_solver, horizon, opts.trajectory_rate_hz)
            .expect("simulate");
        let a = align(&data, &tight, exp.frequency_hz(), &opts, true).expect("align");
        let phase_error = {
            let e = (a.robust_offset_s - truth_offset) / period;
            (e - e.round()).abs() * period
        };
        assert!(
            phase_error < 0.1 && (a.robust_offset_s - truth_offset).abs() < period + 0.1,
            "seed {seed}: robust offset {} +- {} for a true {truth_offset}",
            a.robust_offset_s,
            a.robust_offset_std_s
        );
        assert!(a.robust_offset_std_s.is_finite() && a.robust_offset_std_s < 0.1);
        assert!(
            a.window_s.0 <= truth_offset && truth_offset <= a.window_s.1,
            "seed {seed}: window {:?}",
            a.window_s
        );
        let right = exp
            .simulate(&truth, &opts.check_solver, horizon, opts.trajectory_rate_hz)
            .expect("simulate");
        let d = super::align::best_in(&a.obs, &right, &a.sigma, a.window_s, 0.02);
        assert!(
            (d - truth_offset).abs() < 0.1,
            "seed {seed}: the right model aligns at {d} for a true {truth_offset}"
        );
        assert!(a.window_s.1 - a.window_s.0 <= 2.5 * period + 1e-9);
    }
}

/// Calibration recovers two base-parameter mismatches of a baseline record jointly (the
/// moment per volt 8 % low, the head's drag 25 % high), with standard errors that cover
/// the truth, and leaves the held-out gap at the noise. (With all five factors free the
/// same 3 fps record is explained as well by four factors and a clock offset one drive
/// period off: the reported joint standard errors, 5-10 %, say so.)
#[test]
fn calibrate_recovers_moment_gain_and_head_drag_on_a_baseline() {
    let exp = proof_experiment(DURATION_S);
    let data = record(
        vec![
            factor(EffectKind::MomentGain, 0.92),
            factor(EffectKind::HeadDragScale, 1.25),
        ],
        21,
        0.4,
    );
    let opts = DiagnoseOptions {
        threads: 2,
        ..proof_options(20.0, 2)
    };
    let calib = CalibrateOptions {
        kinds: vec![EffectKind::MomentGain, EffectKind::HeadDragScale],
        ..CalibrateOptions::default()
    };
    let c = calibrate(&exp, &data, &opts, &calib, &NoProgress).expect("calibrate");
    let get = |k: EffectKind| {
        c.parameters
            .iter()
            .find(|p| p.effect == k.name())
            .expect("parameter listed")
            .clone()
    };
    for (k, truth) in [
        (EffectKind::MomentGain, 0.92),
        (EffectKind::HeadDragScale, 1.25),
    ] {
        let p = get(k);
        if k == EffectKind::HeadDragScale && p.status == ParameterStatus::NotSeparable {
            // Honest: on a camera record the head's drag and the thrust's gain trade off.
            assert!(p.partner.is_some(), "{p:?}");
            continue;
        }
        assert_eq!(p.status, ParameterStatus::Fitted, "{}: {p:?}", k.name());
        assert!(
            (p.value - truth).abs() < (3.0 * p.std_error).max(0.03 * truth),
            "{}: {} +- {} for a true {truth}; {c:?}",
            k.name(),
            p.value,
            p.std_error
        );
    }
    assert!(c.gap_before > 2.0, "gap before {}", c.gap_before);
    assert!(c.gap_after < 1.25, "gap after {}; {c:?}", c.gap_after);
    assert!((c.offset_s - 0.4).abs() < 0.05, "offset {}", c.offset_s);
    // Every parameter is accounted for, fitted or with its reason.
    assert_eq!(c.parameters.len(), 2);
    assert!(super::parameter_mismatches().contains(&EffectKind::RelaxationTime));
    assert_eq!(c.correlation.len(), c.fitted_names.len());
}

#[test]
fn merge_multiplies_an_existing_factor_and_appends_the_rest() {
    let merged = merge_effects(
        &[factor(EffectKind::MomentGain, 0.5)],
        &[
            factor(EffectKind::MomentGain, 1.2),
            factor(EffectKind::FinDragScale, 0.9),
        ],
    );
    assert_eq!(merged.len(), 2);
    assert!((merged[0].get("factor").unwrap_or(0.0) - 0.6).abs() < 1e-12);
    assert_eq!(merged[1].kind(), EffectKind::FinDragScale);
}

#[test]
fn calibrate_refuses_an_effect_that_is_not_a_parameter_mismatch() {
    let exp = proof_experiment(DURATION_S);
    let data = record(vec![], 31, 0.0);
    let opts = CalibrateOptions {
        kinds: vec![EffectKind::YawDamping],
        ..CalibrateOptions::default()
    };
    let err = calibrate(&exp, &data, &proof_options(20.0, 1), &opts, &NoProgress)
        .expect_err("yaw damping is an effect, not a base parameter");
    assert!(
        err.to_string().contains("not a parameter mismatch"),
        "{err}"
    );
    let _ = truth_config(EffectKind::MomentGain, 1.0);
}

/// A law entry is a parameter mismatch too: a baseline whose head drag is half way
/// between eq 4.20 and its 10 mm/s value (the mismatch world's law) is calibrated on the
/// fraction's own linear scale, and the value comes back within its error.
#[test]
fn calibrate_fits_head_drag_law_on_its_linear_scale() {
    assert!(super::parameter_mismatches().contains(&EffectKind::HeadDragLaw));
    let exp = proof_experiment(DURATION_S);
    let mut law = EffectKind::HeadDragLaw.default_config();
    law.set("fraction", 0.5);
    let data = record(vec![law], 23, -0.3);
    let opts = DiagnoseOptions {
        threads: 2,
        ..proof_options(20.0, 2)
    };
    let calib = CalibrateOptions {
        kinds: vec![EffectKind::HeadDragLaw],
        ..CalibrateOptions::default()
    };
    let c = calibrate(&exp, &data, &opts, &calib, &NoProgress).expect("calibrate");
    let p = &c.parameters[0];
    assert_eq!(p.effect, "head_drag_law");
    assert_eq!(p.status, ParameterStatus::Fitted, "{c:?}");
    assert!(p.std_error < 0.1, "fraction +- {}", p.std_error);
    assert!(
        (p.value - 0.5).abs() < (3.0 * p.std_error).max(0.05),
        "fraction {} +- {}; {c:?}",
        p.value,
        p.std_error
    );
    assert!(c.gap_after < 1.25, "gap after {}; {c:?}", c.gap_after);
    let merged = merge_effects(&exp.effects, &c.effects);
    assert_eq!(
        merged.last().map(|e| e.kind()),
        Some(EffectKind::HeadDragLaw)
    );
}

/// The seed's own curves (eq 6.1, 6.2, 6.5 and the eq 5.3 map, as the validation renders
/// them) through the calibration with every parameter mismatch: which base parameters
/// close which curve. A measurement for docs/model.md, not a pass/fail threshold:
/// `cargo test -p ipmc-diagnose --release --lib -- --ignored seed_curves_through_calibration --nocapture`.
#[test]
#[ignore = "a measurement of a few minutes, run by hand for docs/model.md"]
fn seed_curves_through_calibration() {
    for sc in super::validate::seed_cases().expect("seed records") {
        let opts = DiagnoseOptions::default();
        let c = calibrate(
            &sc.experiment,
            &sc.data,
            &opts,
            &CalibrateOptions::default(),
            &NoProgress,
        )
        .expect("calibrate");
        let fitted: Vec<String> = c
            .parameters
            .iter()
            .filter(|p| p.status == ParameterStatus::Fitted || p.status == ParameterStatus::AtBound)
            .map(|p| format!("{} {:.3} +- {:.3}", p.effect, p.value, p.std_error))
            .collect();
        let aside: Vec<String> = c
            .parameters
            .iter()
            .filter(|p| p.status != ParameterStatus::Fitted && p.status != ParameterStatus::AtBound)
            .map(|p| format!("{} ({:?})", p.effect, p.status))
            .collect();
        eprintln!(
            "| {} | {:.2} -> {:.2} | {} | {} |",
            sc.label,
            c.gap_before,
            c.gap_after,
            fitted.join("; "),
            aside.join(", ")
        );
        assert!(c.gap_after <= c.gap_before * 1.01, "{}: {c:?}", sc.label);
    }
}
