//! Statistics of a nonlinear least-squares fit at its solution: covariance
//! `s^2 (J^T J)^-1`, standard errors, confidence intervals, information criteria, and the
//! identifiability check that names parameters the data cannot determine.
//!
//! The Jacobian is taken with respect to the physical parameters (the internal Jacobian
//! divided column-wise by `dx/dp`), column-scaled to unit norm and decomposed by SVD:
//! the reciprocal condition number is `sigma_min / sigma_max` of the scaled matrix, and the
//! right singular vectors of the small singular values show which parameters trade off
//! against each other.

use nalgebra::SVD;

use super::error::FitError;
use super::lm::{Minimum, Termination};
use super::param::Param;
use super::special::student_t_quantile;
use crate::DMat;

/// Below this reciprocal condition number of the scaled Jacobian, `J^T J` is treated as
/// singular: the standard errors would exceed the values by many orders of magnitude.
pub const SINGULAR_RCOND: f64 = 1e-10;

/// Above this condition number a warning is attached to the report.
pub const WARN_CONDITION: f64 = 1e6;

/// The result of a nonlinear least-squares fit.
#[derive(Debug, Clone)]
pub struct FitReport {
    /// Parameter names, in the order they were given.
    pub names: Vec<String>,
    /// Fitted physical values.
    pub values: Vec<f64>,
    /// Standard errors `sqrt(diag(cov))` of the physical values.
    pub std_errors: Vec<f64>,
    /// Covariance `s^2 (J^T J)^-1` of the physical values.
    pub covariance: DMat,
    /// Residuals at the solution, as the closure wrote them.
    pub residuals: Vec<f64>,
    /// Sum of squared residuals.
    pub ssr: f64,
    /// Number of residuals.
    pub n_obs: usize,
    /// Residual variance `s^2 = SSR / (n_obs - n_params)`.
    pub residual_variance: f64,
    /// Condition number of the column-scaled Jacobian (1 = orthogonal parameters).
    pub condition_number: f64,
    /// Iterations (Jacobian evaluations) of the minimization.
    pub iterations: usize,
    /// Residual evaluations, Jacobians included.
    pub evaluations: usize,
    /// Why the minimization stopped.
    pub termination: Termination,
    /// Names of parameters held because the data do not determine them (only with
    /// [`super::OnUnidentifiable::Hold`]); NaN standard errors like `at_bound`.
    pub held: Vec<String>,
    /// Names of interval-bounded parameters that ended at a bound. They are held there
    /// for the statistics: their standard errors are NaN and their covariance rows NaN.
    pub at_bound: Vec<String>,
    /// Human-readable cautions (ill-conditioning, iteration limit, strong correlations).
    pub warnings: Vec<String>,
}

impl FitReport {
    /// Index of the parameter called `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Fitted value of the parameter called `name`.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.index(name).map(|i| self.values[i])
    }

    /// Standard error of the parameter called `name`.
    pub fn std_error(&self, name: &str) -> Option<f64> {
        self.index(name).map(|i| self.std_errors[i])
    }

    /// Number of fitted parameters.
    pub fn n_params(&self) -> usize {
        self.values.len()
    }

    /// Residual degrees of freedom `n_obs - n_params`.
    pub fn dof(&self) -> usize {
        self.n_obs - self.n_params()
    }

    /// Standard error of a derived quantity `g(x)` with gradient `dg/dx` at the solution
    /// (delta method: `sqrt(grad^T cov grad)`). Example: `tau_Q = R1 C` has gradient
    /// `[C, R1]` in `(R1, C)`.
    pub fn derived_std_error(&self, gradient: &[f64]) -> f64 {
        let n = self.n_params();
        let mut v = 0.0;
        for i in 0..n {
            for j in 0..n {
                v += gradient[i] * self.covariance[(i, j)] * gradient[j];
            }
        }
        v.max(0.0).sqrt()
    }

    /// Correlation matrix of the parameters.
    pub fn correlation(&self) -> DMat {
        let n = self.n_params();
        DMat::from_fn(n, n, |i, j| {
            let d = self.std_errors[i] * self.std_errors[j];
            if d > 0.0 {
                self.covariance[(i, j)] / d
            } else if i == j {
                1.0
            } else {
                0.0
            }
        })
    }

    /// Symmetric confidence interval `value +- t * se` at `level` (for example 0.95),
    /// with Student's t on the residual degrees of freedom (linearized, exact for
    /// Gaussian noise and a model linear in its parameters).
    pub fn confidence_interval(&self, name: &str, level: f64) -> Option<(f64, f64)> {
        let i = self.index(name)?;
        let t = student_t_quantile(0.5 + 0.5 * level, self.dof() as f64);
        let half = t * self.std_errors[i];
        Some((self.values[i] - half, self.values[i] + half))
    }

    /// Akaike's information criterion for Gaussian errors, `n ln(SSR/n) + 2k`.
    pub fn aic(&self) -> f64 {
        super::stats::aic(self.ssr, self.n_obs, self.n_params())
    }

    /// The Bayesian (Schwarz) information criterion, `n ln(SSR/n) + k ln n`.
    pub fn bic(&self) -> f64 {
        super::stats::bic(self.ssr, self.n_obs, self.n_params())
    }
}

/// Computes the statistics of a minimum (see the module documentation).
pub(crate) fn analyze(params: &[Param], min: Minimum, hold: bool) -> Result<FitReport, FitError> {
    let n = params.len();
    let m = min.residuals.len();
    let names: Vec<String> = params.iter().map(|s| s.name.clone()).collect();
    let values: Vec<f64> = min
        .p
        .iter()
        .zip(params)
        .map(|(p, s)| s.to_external(*p))
        .collect();
    // Jacobian with respect to the physical values.
    let mut jx = min.jacobian.clone();
    for (j, spec) in params.iter().enumerate() {
        let d = spec.derivative(min.p[j]);
        for i in 0..m {
            jx[(i, j)] /= d;
        }
    }
    // Parameters pinned at a bound are held there (an active constraint): the
    // covariance is that of the others.
    let mut free: Vec<usize> = (0..n).filter(|&j| !params[j].at_bound(min.p[j])).collect();
    let mut held: Vec<String> = Vec::new();
    let at_bound: Vec<String> = (0..n)
        .filter(|&j| params[j].at_bound(min.p[j]))
        .map(|j| names[j].clone())
        .collect();
    let ssr = 2.0 * min.cost;
    let s2 = ssr / (m - n) as f64;
    let mut covariance = DMat::from_element(n, n, f64::NAN);
    let condition = loop {
        if free.is_empty() {
            break f64::NAN;
        }
        let jf = DMat::from_fn(m, free.len(), |i, k| jx[(i, free[k])]);
        let free_names: Vec<String> = free.iter().map(|&j| names[j].clone()).collect();
        match inverse_normal_matrix(&jf, &free_names, UnidentifiableHint::Nonlinear) {
            Ok((cov_unit, condition)) => {
                for (a, &i) in free.iter().enumerate() {
                    for (b, &j) in free.iter().enumerate() {
                        covariance[(i, j)] = cov_unit[(a, b)] * s2;
                    }
                }
                break condition;
            }
            // Holding the named parameters leaves a smaller problem to analyze.
            Err(FitError::Unidentifiable { names: bad, .. }) if hold && !bad.is_empty() => {
                free.retain(|&j| !bad.contains(&names[j]));
                held.extend(bad);
            }
            Err(e) => return Err(e),
        }
    };
    let std_errors: Vec<f64> = (0..n)
        .map(|i| {
            let v = covariance[(i, i)];
            if v.is_nan() {
                f64::NAN
            } else {
                v.max(0.0).sqrt()
            }
        })
        .collect();

    let mut warnings = Vec::new();
    for name in &held {
        warnings.push(format!(
            "the data do not determine `{name}`: it is held at its final value and has no standard error"
        ));
    }
    for name in &at_bound {
        let j = names.iter().position(|x| x == name).unwrap_or(0);
        warnings.push(format!(
            "`{name}` ended at a bound of its range ({:.4e}): the data push it further, so it has no standard error; widen the bound or question the model",
            values[j]
        ));
    }
    if condition > WARN_CONDITION {
        warnings.push(format!(
            "the parameters are nearly interdependent (condition number {condition:.1e}); their standard errors are large and strongly correlated"
        ));
    }
    match min.termination {
        Termination::MaxIterations => warnings.push(format!(
            "stopped at the iteration limit ({}) before converging; the values may not be a minimum",
            min.iterations
        )),
        Termination::Stalled => warnings.push(
            "the damping grew without bound: the minimum is located only as accurately as the finite-difference Jacobian allows".into(),
        ),
        _ => {}
    }
    Ok(FitReport {
        names,
        values,
        std_errors,
        covariance,
        residuals: min.residuals,
        ssr,
        n_obs: m,
        residual_variance: s2,
        condition_number: condition,
        iterations: min.iterations,
        evaluations: min.evaluations,
        termination: min.termination,
        held,
        at_bound,
        warnings,
    })
}

/// Which advice an [`FitError::Unidentifiable`] carries.
#[derive(Debug, Clone, Copy)]
pub(crate) enum UnidentifiableHint {
    Nonlinear,
    Linear,
}

/// `(J^T J)^-1` through the SVD of the column-scaled `J`, with the condition number;
/// an [`FitError::Unidentifiable`] naming the parameters of the null directions when the
/// matrix is singular.
pub(crate) fn inverse_normal_matrix(
    jac: &DMat,
    names: &[String],
    hint: UnidentifiableHint,
) -> Result<(DMat, f64), FitError> {
    let n = jac.ncols();
    let m = jac.nrows();
    let hint_text = match hint {
        UnidentifiableHint::Nonlinear => {
            "Fix one of them at a known value, or record data that excites them separately (a richer input, samples before a step)."
        }
        UnidentifiableHint::Linear => {
            "Drop one of the collinear columns (a lower polynomial degree) or add data that separates them."
        }
    };
    let norms: Vec<f64> = (0..n).map(|j| jac.column(j).norm()).collect();
    let dead: Vec<String> = norms
        .iter()
        .zip(names)
        .filter(|(c, _)| c.is_nan() || **c <= 0.0 || c.is_infinite())
        .map(|(_, name)| name.clone())
        .collect();
    if !dead.is_empty() {
        return Err(FitError::Unidentifiable {
            names: dead,
            rcond: 0.0,
            hint: format!("The residuals do not change with these parameters. {hint_text}"),
        });
    }
    let scaled = DMat::from_fn(m, n, |i, j| jac[(i, j)] / norms[j]);
    let svd = SVD::new(scaled, false, true);
    let v_t = svd.v_t.as_ref().ok_or_else(|| {
        FitError::InvalidSetup("singular value decomposition did not converge".into())
    })?;
    let sigma = &svd.singular_values;
    let smax = sigma.iter().cloned().fold(0.0_f64, f64::max);
    let smin = sigma.iter().cloned().fold(f64::INFINITY, f64::min);
    let rcond = if smax > 0.0 { smin / smax } else { 0.0 };
    if rcond.is_nan() || rcond <= SINGULAR_RCOND {
        // Parameters with a large share in any near-null right singular vector.
        let mut involved = vec![false; n];
        for (k, s) in sigma.iter().enumerate() {
            if *s <= SINGULAR_RCOND * smax {
                let row = v_t.row(k);
                let big = row.iter().map(|v| v.abs()).fold(0.0_f64, f64::max);
                for j in 0..n {
                    if row[j].abs() >= 0.2 * big {
                        involved[j] = true;
                    }
                }
            }
        }
        let names: Vec<String> = names
            .iter()
            .zip(&involved)
            .filter(|(_, b)| **b)
            .map(|(n, _)| n.clone())
            .collect();
        return Err(FitError::Unidentifiable {
            names,
            rcond,
            hint: format!("They trade off against each other exactly. {hint_text}"),
        });
    }
    // (J^T J)^-1 = S^-1 V diag(1/sigma^2) V^T S^-1.
    let mut inv = DMat::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            let mut acc = 0.0;
            for k in 0..sigma.len() {
                acc += v_t[(k, i)] * v_t[(k, j)] / (sigma[k] * sigma[k]);
            }
            inv[(i, j)] = acc / (norms[i] * norms[j]);
        }
    }
    Ok((inv, 1.0 / rcond))
}
