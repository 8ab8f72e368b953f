//! Levenberg-Marquardt minimization of `0.5 ||r(x)||^2` with Nielsen's damping update
//! and Moré's diagonal scaling.
//!
//! Each iteration solves `(J^T J + mu D) h = -J^T r` in the internal coordinates (see
//! [`super::param`]), where `D` holds the largest diagonal of `J^T J` seen so far (Moré
//! 1978: the step is then invariant to the units of the parameters). A step is accepted
//! when the gain ratio `rho = (F(p) - F(p + h)) / (L(0) - L(h))` is positive; then
//! `mu *= max(1/3, 1 - (2 rho - 1)^3)` (Nielsen 1999), otherwise `mu *= nu, nu *= 2`.
//! A trial point where the closure fails or returns non-finite residuals counts as a
//! rejected step, so a simulation that diverges for wild parameters only shortens the
//! step.

use nalgebra::Cholesky;

use super::error::{format_params, BoxedError, FitError};
use super::jacobian::{eval_internal, jacobian, Difference};
use super::param::Param;
use super::report::{analyze, FitReport};
use crate::{DMat, DVec};

/// Settings of [`levenberg_marquardt`]. `LmOptions::default()` suits most fits.
#[derive(Debug, Clone, PartialEq)]
pub struct LmOptions {
    /// Largest number of iterations (Jacobian evaluations). Default 200.
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than `ftol` relative. Default 1e-12.
    pub ftol: f64,
    /// Stop when the step is below `xtol (||p|| + xtol)` in internal coordinates. Default 1e-10.
    pub xtol: f64,
    /// Stop when the largest cosine between the residual vector and a Jacobian column is
    /// below `gtol` (MINPACK's scaled gradient test). Default 1e-10.
    pub gtol: f64,
    /// Finite-difference scheme for the Jacobian. Default [`Difference::Central`].
    pub difference: Difference,
    /// Relative finite-difference step; `None` takes the scheme's default
    /// ([`Difference::default_relative_step`]). Default `None`.
    pub relative_step: Option<f64>,
    /// Initial damping relative to the scaled diagonal (`mu_0 = tau`). Default 1e-3.
    pub initial_damping: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            ftol: 1e-12,
            xtol: 1e-10,
            gtol: 1e-10,
            difference: Difference::Central,
            relative_step: None,
            initial_damping: 1e-3,
        }
    }
}

/// Why the minimization stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The residuals are orthogonal to the Jacobian's columns (`gtol`).
    Gradient,
    /// The step became negligible (`xtol`).
    Step,
    /// The cost stopped decreasing (`ftol`).
    Cost,
    /// The residuals are exactly zero.
    ExactFit,
    /// `max_iterations` was reached: the result may not be a minimum.
    MaxIterations,
    /// The damping grew without bound after some progress: the minimum is located to the
    /// accuracy the (finite-difference) Jacobian allows.
    Stalled,
}

impl Termination {
    /// Whether the stop indicates convergence (not an iteration or accuracy limit).
    pub fn converged(self) -> bool {
        matches!(
            self,
            Termination::Gradient | Termination::Step | Termination::Cost | Termination::ExactFit
        )
    }
}

/// The raw outcome of a minimization, before the statistics.
#[derive(Debug, Clone)]
pub(crate) struct Minimum {
    pub p: Vec<f64>,
    pub residuals: Vec<f64>,
    pub jacobian: DMat,
    pub cost: f64,
    pub iterations: usize,
    pub evaluations: usize,
    pub termination: Termination,
}

/// Fits `params` by minimizing the sum of squares of the residuals that `residual`
/// writes, then computes the covariance and standard errors.
///
/// `residual(x, r)` receives the physical parameter values `x` (in the order of
/// `params`) and writes `n_residuals` residuals into `r`, typically
/// `weight * (measured - model)`. Its error type is anything convertible into a boxed
/// error (`ModelError`, `anyhow::Error`, ...).
///
/// Errors: [`FitError::InvalidSetup`], [`FitError::TooFewObservations`],
/// [`FitError::NonFiniteResidual`] / [`FitError::Residual`] at the starting point,
/// [`FitError::NoProgress`] when no step ever lowers the cost, and
/// [`FitError::Unidentifiable`] (naming the parameters) when `J^T J` is singular at the
/// solution.
///
/// ```
/// use ipmc_fit::{levenberg_marquardt, LmOptions, Param};
/// // y = a exp(-t / tau) sampled without noise: the fit recovers a = 2, tau = 0.5.
/// let t: Vec<f64> = (0..50).map(|k| k as f64 * 0.05).collect();
/// let y: Vec<f64> = t.iter().map(|t| 2.0 * (-t / 0.5).exp()).collect();
/// let params = [Param::free("a", 1.0), Param::positive("tau_s", 1.0)];
/// let fit = levenberg_marquardt(&params, t.len(), &LmOptions::default(), |x, r| {
///     for k in 0..t.len() {
///         r[k] = y[k] - x[0] * (-t[k] / x[1]).exp();
///     }
///     Ok::<(), std::convert::Infallible>(())
/// })
/// .unwrap();
/// assert!((fit.value("tau_s").unwrap() - 0.5).abs() < 1e-8);
/// ```
pub fn levenberg_marquardt<E, F>(
    params: &[Param],
    n_residuals: usize,
    options: &LmOptions,
    residual: F,
) -> Result<FitReport, FitError>
where
    E: Into<BoxedError>,
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
{
    levenberg_marquardt_with(
        params,
        n_residuals,
        options,
        OnUnidentifiable::Fail,
        residual,
    )
}

/// What the statistics do with parameters the data cannot determine (a zero Jacobian
/// column, or an exact trade-off with other parameters).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OnUnidentifiable {
    /// Fail with [`FitError::Unidentifiable`] naming them (the default).
    #[default]
    Fail,
    /// Hold them at their final values, list them in [`super::FitReport::held`] with NaN
    /// standard errors and a warning, and analyze the others. For best-effort fits whose
    /// sum of squares matters more than every standard error (model comparison).
    Hold,
}

/// [`levenberg_marquardt`] with a choice of what to do with unidentifiable parameters.
pub fn levenberg_marquardt_with<E, F>(
    params: &[Param],
    n_residuals: usize,
    options: &LmOptions,
    on_unidentifiable: OnUnidentifiable,
    mut residual: F,
) -> Result<FitReport, FitError>
where
    E: Into<BoxedError>,
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
{
    let min = minimize(params, n_residuals, options, &mut residual)?;
    analyze(params, min, on_unidentifiable == OnUnidentifiable::Hold)
}

/// The Levenberg-Marquardt iteration itself (see the module documentation).
pub(crate) fn minimize<E, F>(
    params: &[Param],
    m: usize,
    options: &LmOptions,
    residual: &mut F,
) -> Result<Minimum, FitError>
where
    E: Into<BoxedError>,
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
{
    let n = params.len();
    if n == 0 {
        return Err(FitError::InvalidSetup("no parameters to fit".into()));
    }
    if m <= n {
        return Err(FitError::TooFewObservations {
            n_obs: m,
            n_params: n,
        });
    }
    let names: Vec<String> = params.iter().map(|s| s.name.clone()).collect();
    let mut p = params
        .iter()
        .map(|s| s.to_internal(s.initial))
        .collect::<Result<Vec<f64>, _>>()?;
    let external = |p: &[f64]| -> Vec<f64> {
        p.iter()
            .zip(params)
            .map(|(q, s)| s.to_external(*q))
            .collect()
    };
    let step = options
        .relative_step
        .unwrap_or_else(|| options.difference.default_relative_step());

    let mut x_buf = vec![0.0; n];
    let mut r = vec![0.0; m];
    eval_internal(params, &p, &mut x_buf, &mut r, residual).map_err(|source| {
        FitError::Residual {
            params: format_params(&names, &external(&p)),
            source,
        }
    })?;
    if let Some((index, value)) = r.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(FitError::NonFiniteResidual {
            index,
            value: *value,
            params: format_params(&names, &external(&p)),
        });
    }
    let mut evaluations = 1;
    let mut cost = 0.5 * dot(&r, &r);
    let (mut jac, ev) = jacobian(params, &p, &r, options.difference, step, residual)?;
    evaluations += ev;

    let mut diag_scale = vec![0.0_f64; n];
    let mut mu = options.initial_damping;
    let mut nu = 2.0;
    let mut accepted = 0usize;
    let mut last_failure = String::new();
    let mut r_trial = vec![0.0; m];
    let mut iterations = 0;

    let termination = loop {
        if cost == 0.0 {
            break Termination::ExactFit;
        }
        if iterations >= options.max_iterations {
            break Termination::MaxIterations;
        }
        let jt = jac.transpose();
        let a = &jt * &jac;
        let g = &jt * DVec::from_column_slice(&r);
        // MINPACK's scaled gradient test: the cosine between r and each column of J.
        let rnorm = (2.0 * cost).sqrt();
        let mut gmax = 0.0_f64;
        for j in 0..n {
            let cn = a[(j, j)].sqrt();
            if cn > 0.0 {
                gmax = gmax.max(g[j].abs() / (cn * rnorm));
            }
            diag_scale[j] = diag_scale[j].max(a[(j, j)]);
        }
        if gmax <= options.gtol {
            break Termination::Gradient;
        }
        iterations += 1;
        // Inner loop: raise the damping until a step lowers the cost.
        let mut step_taken = false;
        let mut stop = None;
        while !step_taken {
            let mut damped = a.clone();
            for j in 0..n {
                // A parameter with no effect at all still gets a tiny diagonal so the
                // system stays solvable; the covariance analysis reports it later.
                let d = if diag_scale[j] > 0.0 {
                    diag_scale[j]
                } else {
                    1.0
                };
                damped[(j, j)] += mu * d;
            }
            let h = match Cholesky::new(damped) {
                Some(ch) => ch.solve(&(-&g)),
                None => {
                    mu *= nu;
                    nu *= 2.0;
                    if mu > 1e30 {
                        stop = Some(Termination::Stalled);
                        break;
                    }
                    continue;
                }
            };
            let pnorm = dot(&p, &p).sqrt();
            let hnorm = h.norm();
            if hnorm <= options.xtol * (pnorm + options.xtol) {
                stop = Some(Termination::Step);
                break;
            }
            let p_trial: Vec<f64> = p.iter().zip(h.iter()).map(|(a, b)| a + b).collect();
            let trial = eval_internal(params, &p_trial, &mut x_buf, &mut r_trial, residual);
            evaluations += 1;
            let cost_trial = match trial {
                Ok(()) if r_trial.iter().all(|v| v.is_finite()) => 0.5 * dot(&r_trial, &r_trial),
                Ok(()) => {
                    last_failure = format!(
                        "non-finite residuals at {}",
                        format_params(&names, &external(&p_trial))
                    );
                    f64::INFINITY
                }
                Err(e) => {
                    last_failure = format!(
                        "the residual function failed at {}: {e}",
                        format_params(&names, &external(&p_trial))
                    );
                    f64::INFINITY
                }
            };
            // Predicted reduction of the linear model: L(0) - L(h) = 0.5 h^T (mu D h - g).
            let mut predicted = 0.0;
            for j in 0..n {
                let d = if diag_scale[j] > 0.0 {
                    diag_scale[j]
                } else {
                    1.0
                };
                predicted += 0.5 * h[j] * (mu * d * h[j] - g[j]);
            }
            let actual = cost - cost_trial;
            let rho = if predicted > 0.0 {
                actual / predicted
            } else {
                -1.0
            };
            if rho > 0.0 && actual > 0.0 {
                step_taken = true;
                accepted += 1;
                p = p_trial;
                std::mem::swap(&mut r, &mut r_trial);
                let old_cost = cost;
                cost = cost_trial;
                mu *= (1.0_f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                nu = 2.0;
                let (j, ev) = jacobian(params, &p, &r, options.difference, step, residual)?;
                jac = j;
                evaluations += ev;
                if actual <= options.ftol * old_cost {
                    stop = Some(Termination::Cost);
                }
            } else {
                mu *= nu;
                nu *= 2.0;
                if mu > 1e30 {
                    stop = Some(Termination::Stalled);
                    break;
                }
            }
        }
        if let Some(t) = stop {
            break t;
        }
    };

    // Without a single accepted step the starting point is returned unchanged: that is
    // right when it already is the minimum, but not when every trial point failed.
    let failed_everywhere = accepted == 0
        && !last_failure.is_empty()
        && !matches!(termination, Termination::Gradient | Termination::ExactFit);
    if failed_everywhere || (termination == Termination::Stalled && accepted == 0) {
        let reason = if last_failure.is_empty() {
            "no trial step lowered the cost".to_string()
        } else {
            format!("every trial step failed; the last: {last_failure}")
        };
        return Err(FitError::NoProgress {
            iterations,
            cost,
            reason,
        });
    }
    Ok(Minimum {
        p,
        residuals: r,
        jacobian: jac,
        cost,
        iterations,
        evaluations,
        termination,
    })
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
