//! Errors of the least-squares module, each naming what went wrong and how to fix it.

use thiserror::Error;

/// The error a residual closure may return, boxed so that any error type fits
/// (`ModelError`, `std::io::Error`, `anyhow::Error`, ...).
pub type BoxedError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Everything that can stop a fit.
#[derive(Debug, Error)]
pub enum FitError {
    /// The problem itself is ill-posed: a starting value outside its bound, an empty
    /// parameter list, mismatched lengths.
    #[error("invalid fit setup: {0}")]
    InvalidSetup(String),
    /// Fewer residuals than parameters (or equal: no degrees of freedom for the noise).
    #[error(
        "too few observations: {n_obs} residuals for {n_params} parameters; a fit needs more residuals than parameters"
    )]
    TooFewObservations { n_obs: usize, n_params: usize },
    /// The residuals at the starting point are NaN or infinite.
    #[error(
        "residual {index} is {value} at the starting point {params}; check the data for gaps and the starting values"
    )]
    NonFiniteResidual {
        index: usize,
        value: f64,
        params: String,
    },
    /// The residual closure returned an error where the fit cannot step around it
    /// (at the starting point or while building the Jacobian).
    #[error("the residual function failed at {params}: {source}")]
    Residual {
        params: String,
        #[source]
        source: BoxedError,
    },
    /// `J^T J` is singular: some parameters (or combinations) do not change the residuals.
    #[error(
        "cannot identify {} from these data: J^T J is singular (reciprocal condition number {rcond:.1e}). {hint}",
        names.join(" and ")
    )]
    Unidentifiable {
        /// The parameters involved in the null direction(s) of the Jacobian.
        names: Vec<String>,
        /// Smallest over largest singular value of the column-scaled Jacobian.
        rcond: f64,
        /// What usually helps.
        hint: String,
    },
    /// No trial step lowered the cost even once.
    #[error(
        "no progress after {iterations} iterations (cost {cost:.6e}): {reason}; try other starting values (multi_start) or check that the residuals depend smoothly on the parameters"
    )]
    NoProgress {
        iterations: usize,
        cost: f64,
        reason: String,
    },
}

/// Formats named parameter values for error messages: `{a = 1.0e0, b = 2.0e-3}`.
pub(crate) fn format_params(names: &[String], values: &[f64]) -> String {
    let parts: Vec<String> = names
        .iter()
        .zip(values)
        .map(|(n, v)| format!("{n} = {v:.6e}"))
        .collect();
    format!("{{{}}}", parts.join(", "))
}
