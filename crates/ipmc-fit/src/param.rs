//! Parameters of a fit and their reparameterization for bounds.
//!
//! The optimizer works on unconstrained internal coordinates `p`; the residual closure
//! always sees the physical (external) values `x`:
//!
//! | bound | external value | why |
//! |---|---|---|
//! | [`Bound::Free`] | `x = p` | offsets, signed gains |
//! | [`Bound::Positive`] | `x = exp(p)` | resistances, capacitances, time constants: a step in `p` is a relative step in `x`, so constants spanning decades are fitted evenly and never cross zero |
//! | [`Bound::Interval`] | `x = lo + (hi - lo) / (1 + exp(-p))` | quantities with hard physical limits |
//! | [`Bound::LogInterval`] | `x = exp(ln lo + (ln hi - ln lo) / (1 + exp(-p)))` | positive constants that must stay within some decades (time constants inside a simulation that cannot run with 1e-300 s) |
//!
//! Standard errors are reported for `x` (by the chain rule at the solution), not for `p`.

use super::error::FitError;

/// How a parameter is constrained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// Any real value.
    Free,
    /// Strictly positive (log reparameterization).
    Positive,
    /// Strictly between `lower` and `upper` (logistic reparameterization).
    Interval { lower: f64, upper: f64 },
    /// Strictly between `0 < lower < upper`, logistic in `ln x` (even in decades).
    LogInterval { lower: f64, upper: f64 },
}

/// One fitted parameter: its name (used in reports and error messages), starting value,
/// bound and typical magnitude.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Name shown in reports, with its unit (`r2_ohm`, `current_offset_a`).
    pub name: String,
    /// Starting value, in the parameter's physical unit. Must satisfy the bound strictly.
    pub initial: f64,
    /// Constraint, realized by reparameterization.
    pub bound: Bound,
    /// Typical magnitude of a [`Bound::Free`] parameter, which sets its finite-difference
    /// step (`step = relative_step * max(|x|, scale)`). Default 1; give it when the
    /// parameter is far from 1 in its unit (an offset of a few milliampere: 1e-3).
    /// Ignored for the other bounds, whose internal coordinate is already relative.
    pub scale: f64,
}

impl Param {
    /// An unconstrained parameter.
    pub fn free(name: impl Into<String>, initial: f64) -> Self {
        Self {
            name: name.into(),
            initial,
            bound: Bound::Free,
            scale: 1.0,
        }
    }

    /// A strictly positive parameter (fitted as its logarithm).
    pub fn positive(name: impl Into<String>, initial: f64) -> Self {
        Self {
            name: name.into(),
            initial,
            bound: Bound::Positive,
            scale: 1.0,
        }
    }

    /// A parameter strictly inside `(lower, upper)`.
    pub fn interval(name: impl Into<String>, initial: f64, lower: f64, upper: f64) -> Self {
        Self {
            name: name.into(),
            initial,
            bound: Bound::Interval { lower, upper },
            scale: 1.0,
        }
    }

    /// A positive parameter strictly inside `(lower, upper)`, fitted evenly in decades.
    pub fn log_interval(name: impl Into<String>, initial: f64, lower: f64, upper: f64) -> Self {
        Self {
            name: name.into(),
            initial,
            bound: Bound::LogInterval { lower, upper },
            scale: 1.0,
        }
    }

    /// Sets the typical magnitude of a free parameter (see [`Param::scale`]).
    pub fn with_scale(mut self, scale: f64) -> Self {
        self.scale = scale;
        self
    }

    /// Internal coordinate of the external value `x`, or an error naming the parameter
    /// when `x` violates its bound.
    pub fn to_internal(&self, x: f64) -> Result<f64, FitError> {
        let bad = |why: &str| {
            Err(FitError::InvalidSetup(format!(
                "parameter `{}` starts at {x}, which {why}",
                self.name
            )))
        };
        if !x.is_finite() {
            return bad("is not finite");
        }
        match self.bound {
            Bound::Free => Ok(x),
            Bound::Positive => {
                if x > 0.0 {
                    Ok(x.ln())
                } else {
                    bad("must be positive")
                }
            }
            Bound::Interval { lower, upper } => {
                if lower.partial_cmp(&upper) != Some(std::cmp::Ordering::Less) {
                    return Err(FitError::InvalidSetup(format!(
                        "parameter `{}` has an empty interval [{lower}, {upper}]",
                        self.name
                    )));
                }
                if x > lower && x < upper {
                    let u = (x - lower) / (upper - lower);
                    Ok((u / (1.0 - u)).ln())
                } else {
                    bad(&format!("must lie strictly inside ({lower}, {upper})"))
                }
            }
            Bound::LogInterval { lower, upper } => {
                if lower.is_nan() || lower <= 0.0 || upper <= lower || !upper.is_finite() {
                    return Err(FitError::InvalidSetup(format!(
                        "parameter `{}` needs 0 < lower < upper, got [{lower}, {upper}]",
                        self.name
                    )));
                }
                if x > lower && x < upper {
                    let u = (x / lower).ln() / (upper / lower).ln();
                    Ok((u / (1.0 - u)).ln())
                } else {
                    bad(&format!("must lie strictly inside ({lower}, {upper})"))
                }
            }
        }
    }

    /// External (physical) value of the internal coordinate `p`.
    #[inline]
    pub fn to_external(&self, p: f64) -> f64 {
        match self.bound {
            Bound::Free => p,
            Bound::Positive => p.exp(),
            Bound::Interval { lower, upper } => lower + (upper - lower) / (1.0 + (-p).exp()),
            Bound::LogInterval { lower, upper } => {
                (lower.ln() + (upper / lower).ln() / (1.0 + (-p).exp())).exp()
            }
        }
    }

    /// `dx/dp` at the internal coordinate `p`.
    #[inline]
    pub fn derivative(&self, p: f64) -> f64 {
        match self.bound {
            Bound::Free => 1.0,
            Bound::Positive => p.exp(),
            Bound::Interval { lower, upper } => {
                let s = 1.0 / (1.0 + (-p).exp());
                (upper - lower) * s * (1.0 - s)
            }
            Bound::LogInterval { lower, upper } => {
                let s = 1.0 / (1.0 + (-p).exp());
                self.to_external(p) * (upper / lower).ln() * s * (1.0 - s)
            }
        }
    }

    /// Whether the internal coordinate `p` sits at a bound of an interval (the logistic
    /// is saturated, so the data no longer move the parameter).
    pub fn at_bound(&self, p: f64) -> bool {
        match self.bound {
            Bound::Interval { .. } | Bound::LogInterval { .. } => p.abs() > 16.0,
            _ => false,
        }
    }

    /// The typical magnitude of the internal coordinate, for finite-difference steps.
    #[inline]
    pub(crate) fn internal_scale(&self) -> f64 {
        match self.bound {
            Bound::Free if self.scale.is_finite() && self.scale > 0.0 => self.scale,
            _ => 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transforms_round_trip_and_differentiate() {
        let params = [
            Param::free("a", -3.5),
            Param::positive("b", 2.5e-4),
            Param::interval("c", 0.3, -1.0, 2.0),
            Param::log_interval("d", 2.0e-3, 1e-6, 10.0),
        ];
        for p in &params {
            let q = p.to_internal(p.initial).unwrap();
            assert!((p.to_external(q) - p.initial).abs() < 1e-12 * p.initial.abs().max(1.0));
            let h = 1e-6;
            let fd = (p.to_external(q + h) - p.to_external(q - h)) / (2.0 * h);
            assert!(
                (fd - p.derivative(q)).abs() < 1e-8 * fd.abs().max(1e-12),
                "{}",
                p.name
            );
        }
    }

    #[test]
    fn bounds_are_enforced_at_the_start() {
        assert!(Param::positive("r_ohm", 0.0).to_internal(0.0).is_err());
        let e = Param::interval("k", 3.0, 0.0, 1.0)
            .to_internal(3.0)
            .unwrap_err();
        assert!(e.to_string().contains("`k`"), "{e}");
    }
}
