//! Errors of the control library: bad controller or plant configuration, and numerical
//! failures of the design or of a closed-loop run.

use thiserror::Error;

/// Everything that can go wrong inside `ipmc-control`.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControlError {
    /// A configuration value is outside its valid range; `field` is its dotted path in a
    /// scenario (`controller.gains.speed_v_per_mps`), `hint` says how to fix it.
    #[error("invalid `{field}` = {value}: {reason}")]
    InvalidParameter {
        field: String,
        value: String,
        reason: String,
    },
    /// A transfer function whose denominator is the zero polynomial.
    #[error("transfer function `{name}` has a zero denominator")]
    ZeroDenominator { name: String },
    /// A transfer function that would need derivatives of its input to be realized.
    #[error(
        "`{name}` is not proper (numerator degree {num_degree} > denominator degree {den_degree}), so it cannot be realized as a state space; {hint}"
    )]
    NotProper {
        name: String,
        num_degree: usize,
        den_degree: usize,
        hint: String,
    },
    /// A matrix or a transfer function that had to be inverted is singular.
    #[error("`{name}` is singular: {reason}")]
    Singular { name: String, reason: String },
    /// A plant name that is neither a built-in plant nor a file.
    #[error("unknown plant `{name}`: expected one of {known}, or a path to a plant YAML file (ending in .yaml or .yml)")]
    UnknownPlant { name: String, known: String },
    /// A controller needs a linear plant for its design, and none was given.
    #[error("the `{controller}` controller needs a linear plant for its design: set `controller.plant` to a built-in plant ({known}) or to a plant.yaml written by `ipmc identify plant`")]
    MissingPlant { controller: String, known: String },
    /// A design that cannot be carried out for the given plant (unstable cancellation,
    /// relative degree assumption violated, ...).
    #[error("cannot design the {controller} controller: {reason}")]
    Design { controller: String, reason: String },
    /// Matrix dimensions that do not fit together.
    #[error("dimension mismatch in {what}: {detail}")]
    Dimension { what: String, detail: String },
    /// A numerical iteration (Riccati equation, root finding) did not converge.
    #[error("{what} did not converge after {iterations} iterations (residual {residual:.3e})")]
    NoConvergence {
        what: String,
        iterations: usize,
        residual: f64,
    },
    /// A closed-loop simulation produced NaN or infinite values.
    #[error("the closed loop diverged at t = {t_s:.3} s: {state}")]
    Diverged { t_s: f64, state: String },
    /// The nonlinear simulator failed (divergence, step-size collapse, bad model).
    #[error("the vehicle simulation failed near t = {t_s:.3} s: {message}")]
    Simulation { t_s: f64, message: String },
    /// A reference or measurement signal that cannot be used.
    #[error("invalid signal `{name}`: {reason}")]
    InvalidSignal { name: String, reason: String },
}

impl ControlError {
    /// Shorthand for [`ControlError::InvalidParameter`].
    pub fn invalid(
        field: impl Into<String>,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        ControlError::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`ControlError::Design`].
    pub fn design(controller: impl Into<String>, reason: impl Into<String>) -> Self {
        ControlError::Design {
            controller: controller.into(),
            reason: reason.into(),
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn require_positive(field: &str, value: f64) -> Result<(), ControlError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ControlError::invalid(
            field,
            value,
            "must be a positive, finite number",
        ))
    }
}

/// Checks that `value` is finite and not negative.
pub fn require_non_negative(field: &str, value: f64) -> Result<(), ControlError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ControlError::invalid(
            field,
            value,
            "must be zero or a positive, finite number",
        ))
    }
}

/// Checks that `value` is finite.
pub fn require_finite(field: &str, value: f64) -> Result<(), ControlError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ControlError::invalid(
            field,
            value,
            "must be a finite number",
        ))
    }
}
