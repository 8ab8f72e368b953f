//! One identified constant with its uncertainty, as every identification reports it.

use serde::Serialize;

/// A fitted or derived constant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// Name with unit, as in the scenario file (`r2_ohm`, `tau_q_s`).
    pub name: String,
    /// Value, in the unit of the name.
    pub value: f64,
    /// Standard error (linearized, from the covariance of the fit).
    pub std_error: f64,
    /// How the value was obtained (`fitted`, `derived: tau_Q / C`, `given`).
    pub source: String,
}

impl Estimate {
    /// A fitted constant.
    pub fn fitted(name: &str, value: f64, std_error: f64) -> Self {
        Self {
            name: name.into(),
            value,
            std_error,
            source: "fitted".into(),
        }
    }

    /// A constant derived from fitted ones (`how` gives the formula).
    pub fn derived(name: &str, value: f64, std_error: f64, how: &str) -> Self {
        Self {
            name: name.into(),
            value,
            std_error,
            source: format!("derived: {how}"),
        }
    }

    /// A constant that was given, not fitted (standard error 0).
    pub fn given(name: &str, value: f64, from: &str) -> Self {
        Self {
            name: name.into(),
            value,
            std_error: 0.0,
            source: format!("given ({from})"),
        }
    }

    /// Standard error relative to the value, percent (infinite for a zero value).
    pub fn relative_error_percent(&self) -> f64 {
        100.0 * self.std_error / self.value.abs()
    }
}
