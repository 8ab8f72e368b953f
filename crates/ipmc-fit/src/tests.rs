//! Known-answer tests of the least-squares module: a NIST StRD certified problem, a
//! linear model whose statistics are exact, and each documented error.

use super::*;
use std::convert::Infallible;

/// NIST StRD "Misra1a" (lower difficulty): y = b1 (1 - exp(-b2 x)), 14 observations,
/// certified values b1 = 238.94212918, b2 = 5.5015643181e-4, standard errors
/// 2.7070075241 and 7.2668688436e-6, residual sum of squares 0.12455138894.
#[test]
fn nist_misra1a_certified_values() {
    let y = [
        10.07, 14.73, 17.94, 23.93, 29.61, 35.18, 40.02, 44.82, 50.76, 55.05, 61.01, 66.40, 75.47,
        81.78,
    ];
    let x = [
        77.6, 114.9, 141.1, 190.8, 239.9, 289.0, 332.8, 378.4, 434.8, 477.3, 536.8, 593.1, 689.1,
        760.0,
    ];
    // NIST's first starting point, far from the solution.
    let params = [Param::positive("b1", 500.0), Param::positive("b2", 1e-4)];
    let fit = levenberg_marquardt(&params, 14, &LmOptions::default(), |b, r| {
        for i in 0..14 {
            r[i] = y[i] - b[0] * (1.0 - (-b[1] * x[i]).exp());
        }
        Ok::<(), Infallible>(())
    })
    .unwrap();
    assert!(fit.termination.converged(), "{:?}", fit.termination);
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(
        rel(fit.values[0], 2.3894212918e2) < 1e-7,
        "{}",
        fit.values[0]
    );
    assert!(
        rel(fit.values[1], 5.5015643181e-4) < 1e-7,
        "{}",
        fit.values[1]
    );
    assert!(
        rel(fit.std_errors[0], 2.7070075241) < 1e-4,
        "{}",
        fit.std_errors[0]
    );
    assert!(
        rel(fit.std_errors[1], 7.2668688436e-6) < 1e-4,
        "{}",
        fit.std_errors[1]
    );
    assert!(rel(fit.ssr, 1.2455138894e-1) < 1e-7, "{}", fit.ssr);
}

/// For a model linear in its parameters the LM covariance must equal the exact linear
/// least-squares covariance.
#[test]
fn lm_statistics_equal_linear_least_squares_on_a_linear_model() {
    let t: Vec<f64> = (0..40).map(|k| k as f64 * 0.25).collect();
    // Deterministic, zero-mean-ish disturbance.
    let y: Vec<f64> = t
        .iter()
        .map(|t| 0.5 - 1.5 * t + 0.02 * t * t + 0.3 * (7.3 * t).sin())
        .collect();
    let lin = polyfit(&t, &y, 2).unwrap();
    let params = [
        Param::free("c0", 0.0),
        Param::free("c1", 0.0),
        Param::free("c2", 0.0),
    ];
    let fit = levenberg_marquardt(&params, t.len(), &LmOptions::default(), |c, r| {
        for k in 0..t.len() {
            r[k] = y[k] - (c[0] + c[1] * t[k] + c[2] * t[k] * t[k]);
        }
        Ok::<(), Infallible>(())
    })
    .unwrap();
    for k in 0..3 {
        assert!((fit.values[k] - lin.coefficients[k]).abs() < 1e-9);
        assert!((fit.std_errors[k] / lin.std_errors[k] - 1.0).abs() < 1e-6);
    }
    // A derived quantity: the delta method on c0 + c1 equals its exact variance.
    let c = &lin.linear.covariance;
    let var = c[(0, 0)] + 2.0 * c[(0, 1)] + c[(1, 1)];
    assert!((fit.derived_std_error(&[1.0, 1.0, 0.0]) / var.sqrt() - 1.0).abs() < 1e-6);
    let (lo, hi) = fit.confidence_interval("c1", 0.95).unwrap();
    let t975 = student_t_quantile(0.975, 37.0);
    assert!((hi - lo - 2.0 * t975 * fit.std_errors[1]).abs() < 1e-12);
}

#[test]
fn positivity_is_kept_even_when_the_data_pull_towards_zero() {
    // y = k t with k = 1e-9 and a noise that would make an unconstrained k negative.
    let t: Vec<f64> = (1..=20).map(|k| k as f64).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|t| 1e-9 * t - 1e-6 * (t * 1.7).cos())
        .collect();
    let params = [Param::positive("k", 1.0)];
    let mut seen_nonpositive = false;
    let res = levenberg_marquardt(&params, t.len(), &LmOptions::default(), |k, r| {
        seen_nonpositive |= k[0] <= 0.0;
        for i in 0..t.len() {
            r[i] = y[i] - k[0] * t[i];
        }
        Ok::<(), Infallible>(())
    });
    assert!(!seen_nonpositive);
    // Either it converges to a tiny positive value or reports the parameter as lost.
    match res {
        Ok(fit) => assert!(fit.values[0] > 0.0 && fit.values[0] < 1e-6),
        Err(FitError::Unidentifiable { names, .. }) => assert_eq!(names, ["k"]),
        Err(e) => panic!("unexpected {e}"),
    }
}

#[test]
fn a_product_of_two_parameters_is_reported_unidentifiable() {
    let x: Vec<f64> = (0..10).map(|k| k as f64).collect();
    let params = [
        Param::positive("gain_a", 1.0),
        Param::positive("gain_b", 1.0),
        Param::free("offset", 0.0),
    ];
    let err = levenberg_marquardt(&params, x.len(), &LmOptions::default(), |p, r| {
        for i in 0..x.len() {
            r[i] = 3.0 * x[i] + 1.0 - (p[0] * p[1] * x[i] + p[2]);
        }
        Ok::<(), Infallible>(())
    })
    .unwrap_err();
    match &err {
        FitError::Unidentifiable { names, .. } => assert_eq!(names, &["gain_a", "gain_b"]),
        other => panic!("unexpected {other}"),
    }
    assert!(err.to_string().contains("gain_a and gain_b"), "{err}");
}

#[test]
fn unidentifiable_parameters_can_be_held_instead() {
    let x: Vec<f64> = (0..10).map(|k| k as f64).collect();
    let params = [
        Param::positive("gain_a", 1.0),
        Param::positive("gain_b", 1.0),
        Param::free("offset", 0.0),
    ];
    let fit = levenberg_marquardt_with(
        &params,
        x.len(),
        &LmOptions::default(),
        OnUnidentifiable::Hold,
        |p, r| {
            for i in 0..x.len() {
                r[i] = 3.0 * x[i] + 1.0 + 0.01 * (i as f64).sin() - (p[0] * p[1] * x[i] + p[2]);
            }
            Ok::<(), Infallible>(())
        },
    )
    .unwrap();
    assert_eq!(fit.held, ["gain_a", "gain_b"]);
    assert!((fit.values[0] * fit.values[1] - 3.0).abs() < 0.01);
    assert!(fit.std_errors[0].is_nan() && fit.std_errors[2] > 0.0);
}

#[test]
fn a_parameter_without_effect_is_named() {
    let params = [Param::free("used", 0.0), Param::free("unused", 0.0)];
    let err = levenberg_marquardt(&params, 5, &LmOptions::default(), |p, r| {
        for (i, ri) in r.iter_mut().enumerate() {
            *ri = i as f64 - p[0];
        }
        Ok::<(), Infallible>(())
    })
    .unwrap_err();
    assert!(
        matches!(&err, FitError::Unidentifiable { names, .. } if names == &["unused"]),
        "{err}"
    );
}

#[test]
fn non_finite_and_failing_residuals_are_clear_errors() {
    let params = [Param::free("a", 1.0)];
    let err = levenberg_marquardt(&params, 3, &LmOptions::default(), |_, r| {
        r[0] = 1.0;
        r[1] = f64::NAN;
        r[2] = 0.0;
        Ok::<(), Infallible>(())
    })
    .unwrap_err();
    assert!(
        matches!(err, FitError::NonFiniteResidual { index: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("a = 1.0"), "{err}");

    // The closure fails everywhere except at the starting point and at the Jacobian's
    // one forward probe (the first other point it is asked for).
    let mut probe: Option<f64> = None;
    let err = levenberg_marquardt(
        &params,
        3,
        &LmOptions {
            difference: Difference::Forward,
            ..Default::default()
        },
        |a, r| {
            if a[0] != 1.0 && *probe.get_or_insert(a[0]) != a[0] {
                return Err("simulation diverged".to_string());
            }
            r.iter_mut().for_each(|v| *v = a[0] - 3.0);
            Ok(())
        },
    )
    .unwrap_err();
    match &err {
        FitError::NoProgress { reason, .. } => assert!(reason.contains("diverged"), "{reason}"),
        other => panic!("unexpected {other}"),
    }

    let err = levenberg_marquardt(&params, 1, &LmOptions::default(), |_, r| {
        r[0] = 0.0;
        Ok::<(), Infallible>(())
    })
    .unwrap_err();
    assert!(matches!(
        err,
        FitError::TooFewObservations {
            n_obs: 1,
            n_params: 1
        }
    ));
}

#[test]
fn multi_start_escapes_the_local_minima_of_a_frequency_fit() {
    // y = sin(3 t): started at w = 1 a single fit settles in a local minimum.
    let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.05).collect();
    let y: Vec<f64> = t.iter().map(|t| (3.0 * t).sin()).collect();
    let residual = |w: &[f64], r: &mut [f64]| {
        for k in 0..t.len() {
            r[k] = y[k] - (w[0] * t[k]).sin();
        }
        Ok::<(), Infallible>(())
    };
    let params = [Param::positive("omega_rad_s", 1.0)];
    let single = levenberg_marquardt(&params, t.len(), &LmOptions::default(), residual).unwrap();
    assert!((single.values[0] - 3.0).abs() > 0.1, "{}", single.values[0]);
    let starts = grid_starts(&params, &[vec![0.5, 1.0, 2.0, 2.8, 4.0]]);
    assert_eq!(starts.len(), 5);
    let ms = multi_start(&params, t.len(), &starts, &LmOptions::default(), residual).unwrap();
    assert!(
        (ms.best.values[0] - 3.0).abs() < 1e-9,
        "{}",
        ms.best.values[0]
    );
    assert_eq!(ms.attempts.len(), 5);
    assert!(ms.best.ssr < 1e-12, "{}", ms.best.ssr);
}

#[test]
fn grid_starts_form_the_cartesian_product() {
    let params = [Param::positive("a", 2.0), Param::free("b", 1.0)];
    let s = grid_starts(&params, &[vec![0.5, 2.0], vec![]]);
    assert_eq!(s, vec![vec![1.0, 1.0], vec![4.0, 1.0]]);
}

#[test]
fn a_parameter_at_its_bound_is_held_and_reported() {
    // y = 5 t fitted with a slope limited to (0.1, 2): the slope ends at 2, the offset
    // still gets a standard error.
    let t: Vec<f64> = (0..30).map(|k| k as f64 * 0.1).collect();
    let params = [
        Param::log_interval("slope", 1.0, 0.1, 2.0),
        Param::free("offset", 0.0),
    ];
    let fit = levenberg_marquardt(&params, t.len(), &LmOptions::default(), |x, r| {
        for k in 0..t.len() {
            r[k] = 5.0 * t[k] + 0.3 * (k as f64).sin() - (x[0] * t[k] + x[1]);
        }
        Ok::<(), Infallible>(())
    })
    .unwrap();
    assert_eq!(fit.at_bound, ["slope"]);
    assert!((fit.values[0] - 2.0).abs() < 1e-6, "{}", fit.values[0]);
    assert!(fit.std_errors[0].is_nan());
    assert!(fit.std_errors[1].is_finite() && fit.std_errors[1] > 0.0);
    assert!(fit
        .warnings
        .iter()
        .any(|w| w.contains("`slope` ended at a bound")));
}
