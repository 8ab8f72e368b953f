//! `relaxation_time`: a mismatch of the back-relaxation time constant `tau_u2` of the
//! moment model with relaxation (eq 2.5-2.6; 57.4 s in Table 4.3). Water uptake and the
//! counter-ion set how fast the strip relaxes back after bending; the constant was
//! identified on one strip from one 4 V step (fig 4.18).
//!
//! ```text
//! u/V = K_u C (f tau_u2 s + 1) / ((tau_Q s + 1)(tau_u s + 1))
//! ```
//!
//! Above `1/(2 pi tau_u2)` (3 mHz) the zero raises the moment by `tau_u2 s`: at the 2 Hz
//! drive a longer relaxation time means a proportionally larger flapping moment while a
//! constant bias keeps its static moment `K_u C`. That is what separates it from
//! `moment_gain` in a run with a bias step; in a pure sine run the two look alike.

use serde::{Deserialize, Serialize};

use super::coefficient_law::{default_factor, validate_factor};
use super::Effect;
use crate::dynamics::ModelConfig;
use crate::error::ModelError;

/// A factor on the relaxation time constant `tau_u2` (eq 2.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RelaxationTime {
    /// Factor `f` on `tau_u2` (dimensionless). Default 1 (no change).
    #[serde(default = "default_factor")]
    pub factor: f64,
}

impl Default for RelaxationTime {
    fn default() -> Self {
        Self {
            factor: default_factor(),
        }
    }
}

impl RelaxationTime {
    /// Checks the field; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        validate_factor(prefix, self.factor)
    }
}

impl Effect for RelaxationTime {
    fn name(&self) -> &str {
        "relaxation_time"
    }

    fn adjust_config(&self, config: &mut ModelConfig) {
        config.electrical.tau_u2_s *= self.factor;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_the_configuration() {
        let mut c = ModelConfig::default();
        RelaxationTime { factor: 0.5 }.adjust_config(&mut c);
        assert!((c.electrical.tau_u2_s - 0.5 * 57.3786).abs() < 1e-12);
    }
}
