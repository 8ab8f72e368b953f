//! The steady-state amplitude map `A_ss(v_ref)` of eq 5.3: the amplitude that holds the
//! vehicle at the speed `v_ref`, a cubic fitted to the simulated steady speeds of fig 5.6,
//!
//! `A_ss = 1.4718e6 v^3 - 3.396e4 v^2 + 6.09e2 v - 0.037`, valid for
//! `1.86e-3 <= v <= 10.6e-3` m/s.
//!
//! Outside that range the polynomial is an extrapolation (it turns negative below 6e-5 m/s),
//! so the reference is clamped into the range and the clamp is reported; a reference of zero
//! or below asks the vehicle to stop and gives `A_ss = 0`.

use crate::error::{require_positive, ControlError};
use serde::{Deserialize, Serialize};

/// A polynomial `A_ss(v_ref)` with its valid speed range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteadyAmplitudeConfig {
    /// Coefficients of `A_ss(v)` in volts, descending powers of `v` in m/s. Default eq 5.3:
    /// `[1.4718e6, -3.396e4, 609.0, -0.037]`.
    #[serde(default = "eq_5_3")]
    pub coefficients: Vec<f64>,
    /// Lowest speed the fit is valid for, m/s. Default 1.86e-3 (eq 5.3).
    #[serde(default = "eq_5_3_min")]
    pub speed_min_mps: f64,
    /// Highest speed the fit is valid for, m/s. Default 10.6e-3 (eq 5.3).
    #[serde(default = "eq_5_3_max")]
    pub speed_max_mps: f64,
}

fn eq_5_3() -> Vec<f64> {
    vec![1.4718e6, -3.396e4, 6.09e2, -0.037]
}

fn eq_5_3_min() -> f64 {
    1.86e-3
}

fn eq_5_3_max() -> f64 {
    10.6e-3
}

impl Default for SteadyAmplitudeConfig {
    fn default() -> Self {
        SteadyAmplitudeConfig {
            coefficients: eq_5_3(),
            speed_min_mps: eq_5_3_min(),
            speed_max_mps: eq_5_3_max(),
        }
    }
}

impl SteadyAmplitudeConfig {
    /// Checks the polynomial and its range.
    pub fn validate(&self, field: &str) -> Result<(), ControlError> {
        if self.coefficients.is_empty() || self.coefficients.iter().any(|c| !c.is_finite()) {
            return Err(ControlError::invalid(
                format!("{field}.coefficients"),
                format!("{:?}", self.coefficients),
                "give finite coefficients of A_ss(v) in descending powers of v (m/s), for example eq 5.3's [1.4718e6, -3.396e4, 609, -0.037]",
            ));
        }
        require_positive(&format!("{field}.speed_min_mps"), self.speed_min_mps)?;
        if self.speed_max_mps.partial_cmp(&self.speed_min_mps) != Some(std::cmp::Ordering::Greater)
        {
            return Err(ControlError::invalid(
                format!("{field}.speed_max_mps"),
                self.speed_max_mps,
                format!("must be above speed_min_mps = {}", self.speed_min_mps),
            ));
        }
        Ok(())
    }

    /// The polynomial value at `v`, without clamping.
    pub fn polynomial(&self, v_mps: f64) -> f64 {
        self.coefficients.iter().fold(0.0, |acc, c| acc * v_mps + c)
    }

    /// `A_ss(v_ref)` with the reference clamped into the valid range; the flag tells whether
    /// the clamp acted. A reference at or below zero gives zero (stop).
    pub fn amplitude(&self, v_ref_mps: f64) -> (f64, bool) {
        if v_ref_mps <= 0.0 {
            return (0.0, false);
        }
        let v = v_ref_mps.clamp(self.speed_min_mps, self.speed_max_mps);
        (self.polynomial(v).max(0.0), v != v_ref_mps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_5_3_values() {
        let m = SteadyAmplitudeConfig::default();
        m.validate("a_ss").unwrap();
        // Hand evaluation of eq 5.3 at 5 mm/s: 0.183975 - 0.849 + 3.045 - 0.037 = 2.342975 V.
        let (a, clamped) = m.amplitude(5e-3);
        assert!((a - 2.342975).abs() < 1e-9 && !clamped);
        // The range ends: 0.9877 V at 1.86 mm/s and 4.3556 V at 10.6 mm/s.
        assert!((m.amplitude(1e-3).0 - m.polynomial(1.86e-3)).abs() < 1e-12);
        assert!(m.amplitude(1e-3).1);
        assert!((m.polynomial(1.86e-3) - 0.987723).abs() < 1e-6);
        assert!((m.amplitude(0.02).0 - 4.355592).abs() < 1e-6 && m.amplitude(0.02).1);
        assert_eq!(m.amplitude(0.0), (0.0, false));
        // The map increases over its valid range, so a faster reference needs more amplitude.
        let mut last = 0.0;
        for k in 0..=100 {
            let v = 1.86e-3 + (10.6e-3 - 1.86e-3) * k as f64 / 100.0;
            let a = m.polynomial(v);
            assert!(a > last);
            last = a;
        }
    }
}
