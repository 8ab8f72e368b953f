//! Errors of the physics library: invalid parameters and numerical failures.

use thiserror::Error;

/// Everything that can go wrong inside `ipmc-model`.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// A parameter is outside its physical range; `field` is its dotted path in a scenario.
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        field: String,
        value: f64,
        reason: String,
    },
    /// The state of the integration became NaN or infinite.
    #[error("non-finite state at t = {t_s:.6} s: {state}")]
    NonFinite { t_s: f64, state: String },
    /// The error-controlled step size fell below its floor.
    #[error(
        "step size collapsed to {step_s:.3e} s at t = {t_s:.6} s (the model is too stiff or diverging); state: {state}"
    )]
    StepSizeTooSmall {
        t_s: f64,
        step_s: f64,
        state: String,
    },
    /// The integrator took more steps than allowed.
    #[error("more than {max_steps} steps before t = {t_s:.6} s; raise solver.max_steps or loosen the tolerances")]
    TooManySteps { t_s: f64, max_steps: usize },
    /// A linear system (mass matrix, Newton matrix) could not be solved.
    #[error("singular {what} at t = {t_s:.6} s")]
    Singular { what: &'static str, t_s: f64 },
    /// An input signal could not be built (for example an empty time series).
    #[error("invalid input signal: {0}")]
    InvalidInput(String),
}

impl ModelError {
    /// Shorthand for [`ModelError::InvalidParameter`].
    pub fn invalid(field: impl Into<String>, value: f64, reason: impl Into<String>) -> Self {
        ModelError::InvalidParameter {
            field: field.into(),
            value,
            reason: reason.into(),
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn require_positive(field: &str, value: f64) -> Result<(), ModelError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ModelError::invalid(
            field,
            value,
            "must be a positive, finite number",
        ))
    }
}

/// Checks that `value` is finite and not negative.
pub fn require_non_negative(field: &str, value: f64) -> Result<(), ModelError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ModelError::invalid(
            field,
            value,
            "must be zero or a positive, finite number",
        ))
    }
}

/// Formats a state vector compactly for error messages.
pub fn format_state(y: &[f64]) -> String {
    let parts: Vec<String> = y.iter().map(|v| format!("{v:.4e}")).collect();
    format!("[{}]", parts.join(", "))
}
