//! The isolability analysis on known cases: two drive-chain look-alikes (an electrode
//! resistance and a moment factor both shrink the stroke) that a camera cannot tell
//! apart at a weak strength and a current monitor separates at once (the resistance
//! changes the current, the moment factor does not); and the algebra of the matrix.

use std::sync::Arc;

use super::*;
use crate::NoProgress;
use ipmc_model::dynamics::ModelConfig;

fn sine_experiment() -> (Experiment, InputConfig) {
    let input = InputConfig::sine(4.0, 0.0, 2.0);
    (
        Experiment {
            name: "4 V sine".into(),
            model: ModelConfig::default(),
            effects: Vec::new(),
            input: Arc::new(input.clone()),
        },
        input,
    )
}

fn camera(noise_mm: f64) -> MeasureSpec {
    let mut c = MeasureSpec::new(crate::measure::Instrument::Camera);
    c.noise = noise_mm * 1e-3;
    c.heading_noise_rad = std::f64::consts::SQRT_2 * c.noise / 0.040;
    c
}

#[test]
fn a_current_monitor_separates_a_drive_chain_loss_from_a_moment_factor() {
    let (exp, input) = sine_experiment();
    let options = IsolabilityOptions {
        effects: vec![EffectKind::SurfaceResistance, EffectKind::MomentGain],
        strength: 0.3,
        specs: vec![camera(1.5)],
        duration_s: 20.0,
        input: Some(input.clone()),
        threads: 2,
        ..IsolabilityOptions::default()
    };
    let iso = isolability(&exp, &options, &NoProgress).expect("isolability runs");
    assert_eq!(iso.detectability.len(), 2);
    // Each is detectable on its own ...
    for d in &iso.detectability {
        assert!(d.p_detect > 0.99, "{} P(detect) {}", d.effect, d.p_detect);
    }
    // ... but on the camera one explains the other.
    assert!(
        iso.p[0][1].min(iso.p[1][0]) < 0.5,
        "camera separates them: {:?}",
        iso.p
    );
    assert_eq!(iso.designs.len(), 1, "{:?}", iso.designs);
    let d = &iso.designs[0];
    assert_eq!(
        d.best.as_deref().map(|b| b.starts_with("add a current")),
        Some(true),
        "{:?}",
        d.candidates
    );
    let top = &d.candidates[0];
    assert!(top.p_mean > 0.99 && d.p_now < 0.5, "{top:?} vs {}", d.p_now);
    // The drive stays; the record gains the monitor.
    assert_eq!(d.best_input.as_ref(), Some(&input));
    assert!(d.best_instruments.iter().any(|s| s.starts_with("current:")));
}

#[test]
fn fitting_another_effect_only_reduces_a_signature_and_noise_scales_it() {
    let (exp, input) = sine_experiment();
    let options = IsolabilityOptions {
        effects: vec![EffectKind::HeadDragScale, EffectKind::TetherDrag],
        duration_s: 20.0,
        input: Some(input),
        threads: 2,
        ..IsolabilityOptions::default()
    };
    let iso = isolability(&exp, &options, &NoProgress).expect("isolability runs");
    for a in 0..2 {
        for b in 0..2 {
            assert!(iso.lambda[a][b] <= iso.lambda[a][a] * (1.0 + 1e-9) + 1e-9);
        }
    }
    // Two surge drags: a tether drag explains most of a head drag factor's signature.
    assert!(
        iso.lambda[0][1] < 0.01 * iso.lambda[0][0],
        "{:?}",
        iso.lambda
    );
    // Half the noise is four times every noncentrality.
    let quieter = IsolabilityOptions {
        specs: vec![camera(0.25)],
        groups: Vec::new(),
        ..options
    };
    let q = isolability(&exp, &quieter, &NoProgress).expect("isolability runs");
    let ratio = q.lambda[0][0] / iso.lambda[0][0];
    assert!((ratio - 4.0).abs() < 1e-6, "{ratio}");
}

#[test]
fn a_strength_outside_its_range_is_refused_with_the_field() {
    let (exp, _) = sine_experiment();
    let options = IsolabilityOptions {
        strength: -1.0,
        ..IsolabilityOptions::default()
    };
    match isolability(&exp, &options, &NoProgress) {
        Err(DiagnoseError::Option { field, .. }) => assert_eq!(field, "strength"),
        other => panic!("expected an option error, got {other:?}"),
    }
}
