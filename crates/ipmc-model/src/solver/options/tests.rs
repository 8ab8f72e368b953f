//! The solver options: the defaults are the default accuracy target, a tighter target picks
//! tighter tolerances, each bad field is named, and a scenario's `solver:` block reads with
//! defaults for what it omits and an error for what it misspells.

use super::*;
use serde::de::value::{Error as ValueError, StrDeserializer};
use serde::de::IntoDeserializer;

#[test]
fn defaults_are_the_default_accuracy_target() {
    let o = SolverOptions::default();
    o.validate().unwrap();
    let t = Accuracy::default().tolerances();
    assert_eq!(o.accuracy, Some(Accuracy::default()));
    assert_eq!(Accuracy::default().position_m, 1e-4);
    assert_eq!(Accuracy::default().heading_rad, 1e-4);
    assert_eq!(
        (o.rtol, o.atol, o.max_step_s),
        (t.rtol, t.atol, t.max_step_s)
    );
    assert_eq!(o.method, Method::Rosenbrock);
    assert_eq!(o.initial_step_s, None);
    assert_eq!(o.min_step_s, 1e-12);
    assert_eq!(o.max_steps, 50_000_000);
    assert_eq!(o.jacobian_max_age, 20);
}

#[test]
fn a_tighter_target_picks_tighter_tolerances() {
    let loose = Accuracy::default().tolerances();
    let tight = Accuracy {
        position_m: 1e-6,
        heading_rad: 1e-4,
    }
    .tolerances();
    assert!(tight.rtol < loose.rtol / 10.0, "{tight:?} {loose:?}");
    // The default target picks an rtol whose calibrated worst error is within half
    // the target (3e-4 -> 3.8e-5 m, 3.1e-5 rad; 4e-4 -> 1.8e-4 m is too loose).
    assert!((2.9e-4..3.5e-4).contains(&loose.rtol), "{loose:?}");
    // Monotone: a tighter target never picks a looser rtol.
    let mut last = f64::INFINITY;
    for k in 0..60 {
        let p = 1e-1 * 10f64.powf(-k as f64 / 10.0);
        let r = Accuracy {
            position_m: p,
            heading_rad: 1.0,
        }
        .tolerances()
        .rtol;
        assert!(r <= last, "{p}: {r} after {last}");
        last = r;
    }
    assert!(tight.atol < loose.atol, "{tight:?} {loose:?}");
    // The tighter of the two targets decides.
    let by_heading = Accuracy {
        position_m: 1.0,
        heading_rad: 1e-6,
    }
    .tolerances();
    assert!(by_heading.rtol < loose.rtol / 10.0, "{by_heading:?}");
    let both = Accuracy {
        position_m: 1e-6,
        heading_rad: 1e-6,
    }
    .tolerances();
    assert_eq!(both.rtol, tight.rtol.min(by_heading.rtol));
    let bad = SolverOptions {
        accuracy: Some(Accuracy {
            position_m: 0.0,
            heading_rad: 1e-4,
        }),
        ..SolverOptions::default()
    };
    match bad.validate() {
        Err(ModelError::InvalidParameter { field, .. }) => {
            assert_eq!(field, "solver.accuracy.position_m")
        }
        other => panic!("expected an invalid-parameter error, got {other:?}"),
    }
}

#[test]
fn tight_options_are_the_tolerance_driven_defaults() {
    let o = SolverOptions::tight();
    o.validate().unwrap();
    assert_eq!(o.accuracy, None);
    assert_eq!(o.rtol, 1e-6);
    assert_eq!(o.atol, 1e-9);
    assert_eq!(o.initial_step_s, None);
    assert_eq!(o.max_step_s, 0.01);
    assert_eq!(o.min_step_s, 1e-12);
    assert_eq!(o.max_steps, 50_000_000);
    assert_eq!(o.jacobian_max_age, 20);
}

#[test]
fn each_bad_field_is_named() {
    // Each case spoils one field of the default options.
    type Spoil = fn(&mut SolverOptions);
    let cases: [(Spoil, &str); 11] = [
        (|o| o.top_mode_weight = Some(0.0), "solver.top_mode_weight"),
        (|o| o.top_mode_weight = Some(1.5), "solver.top_mode_weight"),
        (|o| o.top_mode_above_hz = 0.0, "solver.top_mode_above_hz"),
        (|o| o.rtol = 0.0, "solver.rtol"),
        (|o| o.rtol = f64::NAN, "solver.rtol"),
        (|o| o.atol = 0.0, "solver.atol"),
        (|o| o.max_step_s = -1.0, "solver.max_step_s"),
        (|o| o.min_step_s = 0.1, "solver.min_step_s"),
        (|o| o.initial_step_s = Some(1.0), "solver.initial_step_s"),
        (|o| o.max_steps = 0, "solver.max_steps"),
        (|o| o.jacobian_max_age = 0, "solver.jacobian_max_age"),
    ];
    for (spoil, field) in cases {
        let mut o = SolverOptions::default();
        spoil(&mut o);
        match o.validate() {
            Err(ModelError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: expected an invalid-parameter error, got {other:?}"),
        }
    }
}

#[test]
fn method_names_are_snake_case() {
    let parse = |name: &str| {
        let d: StrDeserializer<ValueError> = name.into_deserializer();
        Method::deserialize(d)
    };
    assert_eq!(parse("dopri5").unwrap(), Method::Dopri5);
    assert_eq!(parse("rosenbrock").unwrap(), Method::Rosenbrock);
    assert_eq!(parse("ros34pw2").unwrap(), Method::Ros34pw2);
    assert!(parse("rk45").is_err());
}

fn parse(json: &str) -> Result<SolverOptions, serde_json::Error> {
    serde_json::from_str(json)
}

#[test]
fn missing_fields_take_defaults_and_unknown_fields_are_rejected() {
    // rtol without accuracy: the tolerance-driven settings, as before the target.
    let o = parse(r#"{"rtol": 1e-8, "max_step_s": 0.5}"#).unwrap();
    assert_eq!(o.accuracy, None);
    assert_eq!((o.rtol, o.atol, o.max_step_s), (1e-8, 1e-9, 0.5));
    assert_eq!(o.jacobian_max_age, 20);
    assert_eq!(parse(r#"{"rtol": 1e-8}"#).unwrap().max_step_s, 0.01);

    // Nothing given: the default target.
    assert_eq!(parse("{}").unwrap(), SolverOptions::default());

    // A target picks all three; an explicit field overrides its pick.
    let a = Accuracy {
        position_m: 1e-6,
        heading_rad: 1e-5,
    };
    let o = parse(r#"{"accuracy": {"position_m": 1e-6, "heading_rad": 1e-5}}"#).unwrap();
    assert_eq!(o, SolverOptions::from_accuracy(a));
    let o = parse(r#"{"accuracy": {"position_m": 1e-6}, "rtol": 1e-3}"#).unwrap();
    let picked = Accuracy {
        position_m: 1e-6,
        heading_rad: 1e-4,
    }
    .tolerances();
    assert_eq!(o.rtol, 1e-3);
    assert_eq!((o.atol, o.max_step_s), (picked.atol, picked.max_step_s));
    let o = parse(r#"{"atol": 1e-12, "method": "ros34pw2"}"#).unwrap();
    assert_eq!(o.atol, 1e-12);
    assert_eq!(o.method, Method::Ros34pw2);
    assert_eq!(o.rtol, SolverOptions::default().rtol);
    assert_eq!(o.accuracy, Some(Accuracy::default()));

    // What serialization writes reads back the same.
    for o in [SolverOptions::default(), SolverOptions::tight()] {
        let text = serde_json::to_string(&o).unwrap();
        assert_eq!(parse(&text).unwrap(), o, "{text}");
    }

    let err = parse(r#"{"rtol": 1e-8, "tolerance": 0.5}"#)
        .unwrap_err()
        .to_string();
    assert!(err.contains("tolerance"), "{err}");
    let err = parse(r#"{"accuracy": {"position_mm": 0.1}}"#)
        .unwrap_err()
        .to_string();
    assert!(err.contains("position_mm"), "{err}");
}

#[test]
fn the_top_mode_weight_is_automatic_unless_given_and_plain_for_tolerance_driven_files() {
    // Left out: `None`, which the simulator reads as 1 in open loop and the closed loop as
    // CLOSED_LOOP_TOP_MODE_WEIGHT.
    let o = parse("{}").unwrap();
    assert_eq!((o.top_mode_weight, o.top_mode_above_hz), (None, 50.0));
    assert_eq!(SolverOptions::default().top_mode_weight, None);
    // Given: kept, in either kind of file.
    let o = parse(r#"{"top_mode_weight": 0.1, "top_mode_above_hz": 80}"#).unwrap();
    assert_eq!((o.top_mode_weight, o.top_mode_above_hz), (Some(0.1), 80.0));
    let o = parse(r#"{"rtol": 1e-8, "top_mode_weight": 0.1}"#).unwrap();
    assert_eq!(o.top_mode_weight, Some(0.1));
    // Tolerance-driven files and the tight settings weigh every state alike, so a closed
    // loop's reference run stays a reference.
    assert_eq!(
        parse(r#"{"rtol": 1e-8}"#).unwrap().top_mode_weight,
        Some(1.0)
    );
    assert_eq!(SolverOptions::tight().top_mode_weight, Some(1.0));
}
