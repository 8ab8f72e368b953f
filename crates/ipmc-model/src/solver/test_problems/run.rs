//! Running the reference problems: one run's work counters and global error in units of the
//! tolerance, and the benchmark table of all schemes on all problems.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::time::Instant;

use super::{
    FinLike, HarmonicOscillator, Kepler, ProtheroRobinson, Robertson, TestProblem, VanDerPol,
};
use crate::solver::{Integrator, Method, SolverOptions, SolverStats};

/// Outcome of one benchmark or test run.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Problem name.
    pub problem: String,
    /// Scheme used.
    pub method: Method,
    /// Relative tolerance used.
    pub rtol: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Work counters.
    pub stats: SolverStats,
    /// Wall time, s.
    pub wall_s: f64,
    /// Global error at the end in units of the tolerance: the weighted RMS norm of
    /// `y - y_ref` with weights `atol + rtol |y_ref_i|` (the solver's own local-error norm,
    /// applied to the global error); `None` if the run failed.
    pub error_in_tolerances: Option<f64>,
    /// The failure, if any.
    pub failure: Option<String>,
}

/// Global error of `y` against `reference` in units of the tolerances (see
/// [`RunSummary::error_in_tolerances`]).
pub fn error_in_tolerances(y: &[f64], reference: &[f64], options: &SolverOptions) -> f64 {
    let sum: f64 = y
        .iter()
        .zip(reference)
        .map(|(a, r)| {
            let e = (a - r) / (options.atol + options.rtol * r.abs());
            e * e
        })
        .sum();
    (sum / y.len().max(1) as f64).sqrt()
}

/// Runs `problem` from its initial state to its default end with `options`.
pub fn run_problem<P: TestProblem>(problem: &mut P, options: &SolverOptions) -> RunSummary {
    let y0 = problem.initial_state();
    let t_end = problem.default_end_s();
    let start = Instant::now();
    let result = Integrator::new(options, 0.0, &y0).and_then(|mut integ| {
        integ.advance_to(problem, t_end, &mut |_| {})?;
        Ok(integ)
    });
    let wall_s = start.elapsed().as_secs_f64();
    let mut summary = RunSummary {
        problem: problem.name(),
        method: options.method,
        rtol: options.rtol,
        duration_s: t_end,
        stats: Default::default(),
        wall_s,
        error_in_tolerances: None,
        failure: None,
    };
    match result {
        Ok(integ) => {
            let reference = problem.reference_at_end();
            summary.error_in_tolerances = Some(error_in_tolerances(integ.y(), &reference, options));
            summary.stats = integ.stats().clone();
        }
        Err(e) => summary.failure = Some(e.to_string()),
    }
    summary
}

fn push_row(out: &mut String, r: &RunSummary) {
    let per_s = |v: usize| v as f64 / r.duration_s;
    let _ = writeln!(
        out,
        "{:<50} {:<9} {:>6.0e} {:>8} {:>6} {:>9} {:>6} {:>7} {:>8.0} {:>8.0} {:>9.1} {:>8.0} {}",
        r.problem,
        r.method.scheme_name(),
        r.rtol,
        r.stats.steps,
        r.stats.rejected,
        r.stats.rhs_evals,
        r.stats.jacobian_evals,
        r.stats.lu_factorizations,
        per_s(r.stats.steps),
        per_s(r.stats.rhs_evals),
        r.wall_s * 1e3,
        r.duration_s / r.wall_s.max(1e-12),
        match (&r.error_in_tolerances, &r.failure) {
            (Some(e), _) => format!("{e:.2}"),
            (None, Some(f)) => format!("FAILED: {f}"),
            (None, None) => "-".into(),
        }
    );
}

/// Runs the reference problems with the three schemes and reports, per run: accepted and
/// rejected steps, right-hand-side evaluations (finite-difference Jacobians included),
/// Jacobians, LU factorizations, steps and right-hand sides per simulated second, wall
/// time, real-time factor and the global error at the end in units of the tolerance.
/// Exercised by `cargo test -p ipmc-model --release -- --ignored solver_bench --nocapture`.
pub fn bench_report() -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<50} {:<9} {:>6} {:>8} {:>6} {:>9} {:>6} {:>7} {:>8} {:>8} {:>9} {:>8} error/tol",
        "problem",
        "method",
        "rtol",
        "steps",
        "reject",
        "rhs",
        "jac",
        "lu",
        "steps/s",
        "rhs/s",
        "wall ms",
        "x real"
    );
    let methods = [
        Method::Rosenbrock,
        Method::Rodas4,
        Method::Ros34pw2,
        Method::Dopri5,
    ];
    let mut rosenbrock_rhs = Vec::new();
    for elements in [2, 3, 4, 6] {
        for method in methods {
            for rtol in [1e-4, 1e-6, 1e-8] {
                let options = SolverOptions {
                    method,
                    rtol,
                    ..SolverOptions::tight()
                };
                let r = run_problem(&mut FinLike::new(elements), &options);
                if method == Method::Rosenbrock && rtol == 1e-6 {
                    rosenbrock_rhs.push((elements, r.stats.rhs_evals, r.wall_s));
                }
                push_row(&mut out, &r);
            }
        }
    }
    if let (Some(n2), Some(n4)) = (
        rosenbrock_rhs.iter().find(|r| r.0 == 2),
        rosenbrock_rhs.iter().find(|r| r.0 == 4),
    ) {
        let _ = writeln!(
            out,
            "fin-like, rodas5p, rtol 1e-6: cost growth n = 2 -> 4: {:.2}x right-hand sides, {:.2}x wall time",
            n4.1 as f64 / n2.1 as f64,
            n4.2 / n2.2
        );
    }
    // Over 10 s: the nonlinear variant (reference: a tight Dormand-Prince run) and the
    // top mode undamped (zeta 0) or better damped (zeta 0.05) than the default 1e-3.
    for elements in [2, 4] {
        for method in methods {
            let options = SolverOptions {
                method,
                rtol: 1e-6,
                ..SolverOptions::tight()
            };
            let mut variants = [
                FinLike::nonlinear(elements),
                FinLike::with_top_damping(elements, 0.0),
                FinLike::with_top_damping(elements, 0.05),
            ];
            for p in variants.iter_mut() {
                p.end_s = 10.0;
                push_row(&mut out, &run_problem(p, &options));
            }
        }
    }
    for method in methods {
        let unbounded = |rtol: f64, atol: f64| SolverOptions {
            method,
            rtol,
            atol,
            max_step_s: f64::INFINITY,
            ..SolverOptions::tight()
        };
        push_row(
            &mut out,
            &run_problem(&mut VanDerPol::stiff(), &unbounded(1e-6, 1e-6)),
        );
        push_row(
            &mut out,
            &run_problem(&mut Robertson::default(), &unbounded(1e-6, 1e-10)),
        );
        let options = unbounded(1e-6, 1e-9);
        push_row(
            &mut out,
            &run_problem(&mut ProtheroRobinson { lambda_per_s: 1e5 }, &options),
        );
        push_row(
            &mut out,
            &run_problem(&mut Kepler { eccentricity: 0.5 }, &options),
        );
        push_row(
            &mut out,
            &run_problem(
                &mut HarmonicOscillator {
                    omega_rad_s: 2.0 * PI,
                },
                &options,
            ),
        );
    }
    out
}
