//! Behaviour of the integrators on the reference problems of [`super::test_problems`].
//!
//! Each test states its tolerance or bound next to the assertion. Bounds on step counts
//! are about 1.5-3 times the counts measured when the test was written (recorded in the
//! comments), so that they catch a real regression, not a changed rounding.

use super::test_problems::*;
use super::*;
use crate::ModelError;

const ALL: [Method; 3] = [Method::Rosenbrock, Method::Ros34pw2, Method::Dopri5];

/// Options that make the error control accept every step, so that the integrator takes
/// fixed steps of size `h` (the last one lands on the end time).
fn fixed_step(method: Method, h: f64, jacobian_max_age: usize) -> SolverOptions {
    SolverOptions {
        method,
        rtol: 0.5,
        atol: 1e6,
        initial_step_s: Some(h),
        max_step_s: h,
        min_step_s: 0.0,
        jacobian_max_age,
        ..SolverOptions::tight()
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Global error at `t_end` of fixed steps `h`, `h/2`, `h/4`; returns the observed orders
/// `log2(e(h) / e(h/2))`, `log2(e(h/2) / e(h/4))`.
fn observed_orders<P: TestProblem + Clone>(
    problem: &P,
    method: Method,
    h: f64,
    t_end: f64,
    jacobian_max_age: usize,
) -> [f64; 2] {
    let exact = problem.exact(t_end).unwrap();
    let errors: Vec<f64> = (0..3)
        .map(|k| {
            let hk = h / f64::from(1 << k);
            let mut p = problem.clone();
            let mut integ = Integrator::new(
                &fixed_step(method, hk, jacobian_max_age),
                0.0,
                &p.initial_state(),
            )
            .unwrap();
            // Only the age limit decides when the Jacobian is replaced.
            integ.freeze_jacobian_age_rule();
            integ.advance_to(&mut p, t_end, &mut |_| {}).unwrap();
            let steps = integ.stats().steps as f64;
            assert!(
                (steps - t_end / hk).abs() <= 1.0,
                "{method:?}: {steps} steps for h = {hk}, not fixed"
            );
            max_abs_diff(integ.y(), &exact)
        })
        .collect();
    [
        (errors[0] / errors[1]).log2(),
        (errors[1] / errors[2]).log2(),
    ]
}

#[test]
fn convergence_orders_under_step_halving() {
    let kepler = Kepler { eccentricity: 0.3 };
    // (method, Jacobian age, expected order, accepted range of the observed order).
    // Age 1 = exact Jacobian at every step; age 1000 = the Jacobian of t = 0 for the whole
    // run, the W-method situation. Measured: Rodas5P 5.3/5.2 (fresh) and 2.1/2.0 (frozen:
    // it is a W-method of order 2 only), ROS34PW2 3.1/3.1 (fresh) and 3.1/3.0 (frozen: a
    // W-method of order 3), Dopri5 5.3/5.2.
    let cases = [
        (Method::Rosenbrock, 1, 4.6..6.0),
        (Method::Rosenbrock, 1000, 1.8..3.0),
        (Method::Ros34pw2, 1, 2.8..3.6),
        (Method::Ros34pw2, 1000, 2.8..3.8),
        (Method::Rodas4, 1, 3.6..5.0),
        (Method::Dopri5, 1, 4.6..6.0),
    ];
    for (method, age, range) in cases {
        let orders = observed_orders(&kepler, method, 1.0 / 32.0, 1.0, age);
        for o in orders {
            assert!(
                range.contains(&o),
                "{method:?}, Jacobian age {age}: observed orders {orders:?}, expected {range:?}"
            );
        }
    }
}

#[test]
fn non_autonomous_problems_converge_with_full_order() {
    // Prothero-Robinson with lambda = 1 (not stiff) exercises the df/dt terms; with a
    // frozen Jacobian the W-method ROS34PW2 keeps order 3, and Rodas5P (df/dt refreshed
    // each step, df/dy exact here since it is constant) keeps order 5. Steps 1/2, 1/4, 1/8
    // over 2 s (smaller ones reach the rounding floor of the finite-difference df/dt).
    // Measured: 5.1/5.1, 2.8/2.9, 5.2/5.1.
    let pr = ProtheroRobinson { lambda_per_s: 1.0 };
    let cases = [
        (Method::Rosenbrock, 1000, 4.6..6.0),
        (Method::Ros34pw2, 1000, 2.7..3.6),
        (Method::Dopri5, 1, 4.6..6.0),
    ];
    for (method, age, range) in cases {
        let orders = observed_orders(&pr, method, 1.0 / 2.0, 2.0, age);
        for o in orders {
            assert!(
                range.contains(&o),
                "{method:?}: observed orders {orders:?}, expected {range:?}"
            );
        }
    }
}

#[test]
fn global_error_is_proportional_to_the_tolerance() {
    // Kepler e = 0.5 over 5 s at rtol 1e-5, 1e-7, 1e-9 (atol = rtol / 1000): the global
    // error must fall with the tolerance, by at least 10x per 100x of tolerance, and stay
    // within 300 tolerances. Measured global errors: Rodas5P 3.1e-6, 2.0e-8, 1.6e-10;
    // ROS34PW2 4.1e-6, 3.6e-8, 3.7e-10; Dopri5 2.7e-5, 5.8e-7, 6.0e-9.
    for method in ALL {
        let mut errors = Vec::new();
        for rtol in [1e-5, 1e-7, 1e-9] {
            let options = SolverOptions {
                method,
                rtol,
                atol: rtol * 1e-3,
                max_step_s: f64::INFINITY,
                ..SolverOptions::tight()
            };
            let r = run_problem(&mut Kepler { eccentricity: 0.5 }, &options);
            errors.push(r.error_in_tolerances.unwrap() * rtol);
        }
        let msg = format!("{method:?}: global errors {errors:?} at rtol 1e-5, 1e-7, 1e-9");
        assert!(errors[1] < errors[0] / 10.0, "{msg}");
        assert!(errors[2] < errors[1] / 10.0, "{msg}");
        for (e, rtol) in errors.iter().zip([1e-5, 1e-7, 1e-9]) {
            assert!(e / rtol < 300.0, "{msg}");
        }
    }
}

#[test]
fn van_der_pol_mu_1000_matches_the_published_reference() {
    // Stiff Van der Pol (eps = 1e-6, mu = 1000) on [0, 2], rtol = atol = 1e-6, against the
    // test-set reference (within 20 tolerances). Measured: Rodas5P 758 steps (error 0.14
    // tolerances by finite differences, 760 steps and 0.13 analytic), ROS34PW2 4400 (0.10);
    // Dormand-Prince needs 1.16 million (its stability limit), so it is left to the
    // benchmark.
    for (method, max_steps) in [(Method::Rosenbrock, 1500), (Method::Ros34pw2, 9000)] {
        for analytic in [false, true] {
            let options = SolverOptions {
                method,
                rtol: 1e-6,
                atol: 1e-6,
                max_step_s: f64::INFINITY,
                ..SolverOptions::tight()
            };
            let mut p = VanDerPol {
                epsilon: 1e-6,
                analytic_jacobian: analytic,
            };
            let r = run_problem(&mut p, &options);
            let e = r.error_in_tolerances.unwrap_or(f64::INFINITY);
            assert!(
                e < 20.0,
                "{method:?} analytic={analytic}: error {e} tolerances; {r:?}"
            );
            assert!(
                r.stats.steps < max_steps,
                "{method:?}: {} steps, bound {max_steps}",
                r.stats.steps
            );
        }
    }
}

#[test]
fn robertson_matches_the_published_reference_and_conserves_mass() {
    // Robertson on [0, 40], rtol 1e-6, atol 1e-10. Measured: Rodas5P 92 steps,
    // ROS34PW2 342; Dormand-Prince 34 585 (stability-limited).
    for (method, max_steps) in [
        (Method::Rosenbrock, 300),
        (Method::Ros34pw2, 1000),
        (Method::Dopri5, 70_000),
    ] {
        let options = SolverOptions {
            method,
            rtol: 1e-6,
            atol: 1e-10,
            max_step_s: f64::INFINITY,
            ..SolverOptions::tight()
        };
        let mut p = Robertson::default();
        let mut integ = Integrator::new(&options, 0.0, &p.initial_state()).unwrap();
        integ.advance_to(&mut p, 40.0, &mut |_| {}).unwrap();
        let y = integ.y();
        for (i, (a, r)) in y.iter().zip(&ROBERTSON_REFERENCE_AT_40).enumerate() {
            // 2e-5 relative: the published values have 10 digits, the run rtol 1e-6.
            assert!(
                (a - r).abs() <= 2e-5 * r.abs(),
                "{method:?}: y{} = {a} vs {r}",
                i + 1
            );
        }
        let mass: f64 = y.iter().sum();
        assert!((mass - 1.0).abs() < 1e-9, "{method:?}: mass {mass}");
        assert!(
            integ.stats().steps < max_steps,
            "{method:?}: {} steps, bound {max_steps}",
            integ.stats().steps
        );
    }
}

#[test]
fn fin_like_problem_is_accurate_and_the_top_mode_does_not_limit_the_step() {
    // The linear fin stand-in at n = 4 (top mode 1286 Hz, damping ratio 1e-3) over 8 s at
    // rtol 1e-6, against its exact solution. After the start-up transient (the 0.5 V bias
    // switched on at t = 0 rings the beam modes for a few seconds) the Rosenbrock step is
    // set by the 2 Hz drive: over [4 s, 8 s] the mean step must exceed 10 / omega_top
    // (Dormand-Prince is held below 3.3 / omega_top by its stability region).
    // Measured: Rodas5P mean step 6.2 ms = 50 / omega_top, error 0.03 tolerances.
    let mut p = FinLike::new(4);
    let omega_top = p.top_mode_rad_s();
    let options = SolverOptions::tight();
    let mut integ = Integrator::new(&options, 0.0, &p.initial_state()).unwrap();
    integ.advance_to(&mut p, 4.0, &mut |_| {}).unwrap();
    let steps_before = integ.stats().steps;
    integ.advance_to(&mut p, 8.0, &mut |_| {}).unwrap();
    let mean_step = 4.0 / (integ.stats().steps - steps_before) as f64;
    assert!(
        mean_step * omega_top > 10.0,
        "mean step {mean_step} s = {} / omega_top",
        mean_step * omega_top
    );
    let exact = p.exact(8.0).unwrap();
    let e = error_in_tolerances(integ.y(), &exact, &options);
    assert!(e < 5.0, "global error {e} tolerances");
}

/// The right-hand side, the end point and three interior points of every step of
/// `method` on Kepler, against a tight Dormand-Prince solution started from the step's own
/// initial value: returns the largest local interpolation error for fixed steps `h`.
fn local_dense_error(method: Method, h: f64) -> f64 {
    let tight = SolverOptions::dopri5_reference(1e-13, 1e-16);
    let local = |y0: &[f64], t0: f64, t1: f64| {
        let mut p = Kepler { eccentricity: 0.3 };
        let mut i = Integrator::new(&tight, t0, y0).unwrap();
        i.advance_to(&mut p, t1, &mut |_| {}).unwrap();
        i.y().to_vec()
    };
    let mut p = Kepler { eccentricity: 0.3 };
    let mut integ = Integrator::new(&fixed_step(method, h, 1), 0.0, &p.initial_state()).unwrap();
    let mut worst = 0.0_f64;
    let (mut y0, mut out) = (vec![0.0; 4], vec![0.0; 4]);
    integ
        .advance_to(&mut p, 1.0, &mut |i| {
            i.interpolate(i.t_prev(), &mut y0);
            for frac in [0.25, 0.5, 0.8] {
                let t = i.t_prev() + frac * (i.t() - i.t_prev());
                i.interpolate(t, &mut out);
                worst = worst.max(max_abs_diff(&out, &local(&y0, i.t_prev(), t)));
            }
            // The polynomial ends exactly on the accepted state.
            i.interpolate(i.t(), &mut out);
            assert!(max_abs_diff(&out, i.y()) < 1e-14);
        })
        .unwrap();
    worst
}

#[test]
fn dense_output_is_at_least_third_order() {
    // A local interpolation error of order p + 1 shrinks 2^(p+1) times per step halving.
    // Hermite (Rosenbrock schemes): p = 3, so at least 2^3.5; Dormand-Prince's quartic
    // interpolant: p = 4, at least 2^4.5. Measured ratios: Rodas5P 2^4.0, ROS34PW2 2^4.4
    // (its own step error is O(h^4) as well), Dopri5 2^5.0.
    for (method, min_log2) in [
        (Method::Rosenbrock, 3.5),
        (Method::Ros34pw2, 3.5),
        (Method::Dopri5, 4.5),
    ] {
        let e1 = local_dense_error(method, 1.0 / 16.0);
        let e2 = local_dense_error(method, 1.0 / 32.0);
        let ratio = (e1 / e2).log2();
        assert!(
            ratio > min_log2,
            "{method:?}: local dense errors {e1:e}, {e2:e}, ratio 2^{ratio}"
        );
    }
}

#[test]
fn steps_land_exactly_on_the_limit_and_never_pass_it() {
    for method in ALL {
        let mut p = HarmonicOscillator { omega_rad_s: 3.0 };
        let mut integ = Integrator::new(
            &SolverOptions {
                method,
                ..SolverOptions::tight()
            },
            0.0,
            &p.initial_state(),
        )
        .unwrap();
        // Controller-like updates every 0.1 s: each advance ends exactly on k * 0.1.
        for k in 1..=20 {
            let t_k = f64::from(k) * 0.1;
            integ
                .advance_to(&mut p, t_k, &mut |i| {
                    assert!(i.t() <= t_k, "{method:?} passed {t_k}")
                })
                .unwrap();
            assert_eq!(integ.t(), t_k, "{method:?}");
        }
        // A single step towards a far limit stops before it; towards a close one it lands.
        integ.step(&mut p, 100.0).unwrap();
        assert!(integ.t() < 100.0);
        let close = integ.t() + 1e-5;
        integ.step(&mut p, close).unwrap();
        assert_eq!(integ.t(), close, "{method:?}");
        let exact = p.exact(close).unwrap();
        assert!(max_abs_diff(integ.y(), &exact) < 1e-4, "{method:?}");
    }
}

#[test]
fn restart_after_a_discontinuous_input_keeps_the_accuracy() {
    // The input steps at t = 1 s; the caller stops there and restarts. The state at 2 s
    // must match the exact solution to the tolerance (rtol 1e-6: within 5 tolerances),
    // and the first step after the restart must be a cautious one.
    let p0 = SwitchedDecay {
        tau_s: 0.2,
        t_switch_s: 1.0,
    };
    for method in ALL {
        let options = SolverOptions {
            method,
            ..SolverOptions::tight()
        };
        let mut p = p0.clone();
        let mut integ = Integrator::new(&options, 0.0, &p.initial_state()).unwrap();
        integ.advance_to(&mut p, 1.0, &mut |_| {}).unwrap();
        let h_before = integ.next_step_s().unwrap();
        integ.restart();
        assert_eq!(integ.next_step_s(), None);
        integ.step(&mut p, 2.0).unwrap();
        let h_after = integ.t() - integ.t_prev();
        assert!(
            h_after < h_before,
            "{method:?}: step after restart {h_after} vs {h_before}"
        );
        integ.advance_to(&mut p, 2.0, &mut |_| {}).unwrap();
        let e = error_in_tolerances(integ.y(), &p.exact(2.0).unwrap(), &options);
        assert!(e < 5.0, "{method:?}: error {e} tolerances");
    }
}

#[test]
fn set_state_continues_from_the_new_state() {
    for method in ALL {
        let mut p = ExponentialDecay {
            rates_per_s: vec![1.0, 3.0],
        };
        let options = SolverOptions {
            method,
            ..SolverOptions::tight()
        };
        let mut integ = Integrator::new(&options, 0.0, &p.initial_state()).unwrap();
        integ.advance_to(&mut p, 0.5, &mut |_| {}).unwrap();
        integ.set_state(&[2.0, -1.0]);
        let mut out = [0.0; 2];
        integ.interpolate(0.5, &mut out);
        assert_eq!(out, [2.0, -1.0]);
        assert_eq!(integ.t_prev(), 0.5);
        integ.advance_to(&mut p, 1.5, &mut |_| {}).unwrap();
        let expected = [2.0 * (-1.0_f64).exp(), -(-3.0_f64).exp()];
        for (a, b) in integ.y().iter().zip(expected) {
            assert!((a - b).abs() < 1e-5 * b.abs(), "{method:?}: {a} vs {b}");
        }
    }
}

#[test]
fn harmonic_oscillator_conserves_energy_at_tight_tolerance() {
    // 10 s (10 periods at 2 pi rad/s) at rtol 1e-10: relative energy drift below 1e-6.
    for method in ALL {
        let options = SolverOptions {
            method,
            rtol: 1e-10,
            atol: 1e-12,
            ..SolverOptions::tight()
        };
        let mut p = HarmonicOscillator {
            omega_rad_s: 2.0 * std::f64::consts::PI,
        };
        let e0 = p.energy(&p.initial_state());
        let mut integ = Integrator::new(&options, 0.0, &p.initial_state()).unwrap();
        integ.advance_to(&mut p, 10.0, &mut |_| {}).unwrap();
        let drift = (p.energy(integ.y()) - e0).abs() / e0;
        assert!(drift < 1e-6, "{method:?}: energy drift {drift:e}");
    }
}

#[test]
fn blow_up_stops_with_an_error_naming_a_time_near_the_singularity() {
    // y' = y^2 from y(0) = 1 blows up at t = 1. The run must end in an error that names a
    // time within 1e-6 s of the singularity and the state there (beyond 100 in magnitude).
    // A linearly implicit scheme may step a hair past the pole before the step collapses
    // (measured: Rodas5P stops at t = 1 + 6e-8 with y = 2.5e11), but never returns Ok.
    for method in ALL {
        let options = SolverOptions {
            method,
            ..SolverOptions::tight()
        };
        let mut p = BlowUp;
        let mut integ = Integrator::new(&options, 0.0, &p.initial_state()).unwrap();
        let err = integ.advance_to(&mut p, 2.0, &mut |_| {}).unwrap_err();
        let (t, state) = match &err {
            ModelError::StepSizeTooSmall { t_s, state, .. } => (*t_s, state.clone()),
            ModelError::NonFinite { t_s, state } => (*t_s, state.clone()),
            other => panic!("{method:?}: unexpected error {other:?}"),
        };
        assert!((0.99..1.0 + 1e-6).contains(&t), "{method:?}: t = {t}");
        assert!(integ.t() < 1.0 + 1e-6, "{method:?}: t = {}", integ.t());
        assert!(
            integ.y()[0].abs() > 100.0 || integ.y()[0].is_nan(),
            "{method:?}"
        );
        assert!(state.starts_with('[') && state.contains('e'), "{state}");
        let msg = err.to_string();
        assert!(
            msg.contains("t = 0.99") || msg.contains("t = 1.00000"),
            "{method:?}: {msg}"
        );
    }
}

/// Returns NaN once `t > 0.5`, as a model does when its state leaves the physical domain.
struct GoesNan;

impl OdeSystem for GoesNan {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = if t > 0.5 { f64::NAN } else { -y[0] };
        dy[1] = 1.0;
    }
}

#[test]
fn non_finite_derivatives_are_reported_with_time_and_state() {
    for method in ALL {
        let options = SolverOptions {
            method,
            ..SolverOptions::tight()
        };
        let mut integ = Integrator::new(&options, 0.0, &[1.0, 0.0]).unwrap();
        let err = integ
            .advance_to(&mut GoesNan, 1.0, &mut |_| {})
            .unwrap_err();
        match &err {
            ModelError::NonFinite { t_s, state }
            | ModelError::StepSizeTooSmall { t_s, state, .. } => {
                assert!((0.49..=0.5).contains(t_s), "{method:?}: t = {t_s}");
                // The second state entry equals the time: the reported state is the last
                // good one, at the reported time.
                assert!(state.contains("e-1"), "{method:?}: {state}");
            }
            ModelError::Singular { t_s, .. } => {
                assert!((0.49..=0.5).contains(t_s), "{method:?}: t = {t_s}")
            }
            other => panic!("{method:?}: unexpected error {other:?}"),
        }
        assert!(integ.y().iter().all(|v| v.is_finite()), "{method:?}");
    }
    // A non-finite initial state is refused at once.
    let err = Integrator::new(&SolverOptions::tight(), 0.0, &[f64::NAN]).unwrap_err();
    assert!(matches!(err, ModelError::NonFinite { t_s, .. } if t_s == 0.0));
}

#[test]
fn step_budget_and_bad_calls_are_errors() {
    let options = SolverOptions {
        max_steps: 10,
        ..SolverOptions::tight()
    };
    let mut p = Kepler { eccentricity: 0.5 };
    let mut integ = Integrator::new(&options, 0.0, &p.initial_state()).unwrap();
    let err = integ.advance_to(&mut p, 5.0, &mut |_| {}).unwrap_err();
    assert!(
        matches!(err, ModelError::TooManySteps { max_steps: 10, t_s } if t_s > 0.0 && t_s < 5.0),
        "{err:?}"
    );
    // Limits at or before the current time, and a system of another dimension.
    let mut integ = Integrator::new(&SolverOptions::tight(), 1.0, &[1.0]).unwrap();
    let mut decay = ExponentialDecay {
        rates_per_s: vec![1.0],
    };
    assert!(matches!(
        integ.step(&mut decay, 1.0),
        Err(ModelError::InvalidInput(_))
    ));
    assert!(matches!(
        integ.advance_to(&mut decay, 0.5, &mut |_| {}),
        Err(ModelError::InvalidInput(_))
    ));
    integ.advance_to(&mut decay, 1.0, &mut |_| {}).unwrap();
    let mut wrong = ExponentialDecay {
        rates_per_s: vec![1.0, 2.0],
    };
    assert!(matches!(
        integ.step(&mut wrong, 2.0),
        Err(ModelError::InvalidInput(_))
    ));
    // Invalid options are refused by the constructor, naming the field.
    let bad = SolverOptions {
        rtol: -1.0,
        ..SolverOptions::tight()
    };
    assert!(matches!(
        Integrator::new(&bad, 0.0, &[1.0]),
        Err(ModelError::InvalidParameter { field, .. }) if field == "solver.rtol"
    ));
}

#[test]
fn stats_count_the_work() {
    let mut p = Robertson {
        analytic_jacobian: true,
    };
    let options = SolverOptions {
        rtol: 1e-6,
        atol: 1e-10,
        max_step_s: f64::INFINITY,
        ..SolverOptions::tight()
    };
    let mut integ = Integrator::new(&options, 0.0, &p.initial_state()).unwrap();
    integ.advance_to(&mut p, 40.0, &mut |_| {}).unwrap();
    let s = integ.stats().clone();
    // Rodas5P: 7 new stages per attempt, one derivative per accepted step, one df/dt per
    // step and per Jacobian, one initial derivative and one initial-step probe; the
    // Jacobian itself is analytic here and costs no right-hand side.
    let attempts = s.steps + s.rejected;
    assert!(s.rhs_evals >= 7 * attempts + s.steps, "{s:?}");
    assert!(
        s.rhs_evals <= 7 * attempts + 2 * s.steps + s.jacobian_evals + 2,
        "{s:?}"
    );
    assert!(s.lu_factorizations <= attempts, "{s:?}");
    assert!(
        s.jacobian_evals >= s.steps / options.jacobian_max_age,
        "{s:?}"
    );
    assert_eq!(integ.scheme_name(), "Rodas5P");
}

#[test]
#[ignore = "benchmark: cargo test -p ipmc-model --release -- --ignored solver_bench --nocapture"]
fn solver_bench() {
    let report = bench_report();
    println!("{report}");
    assert!(!report.contains("FAILED"), "{report}");
}
