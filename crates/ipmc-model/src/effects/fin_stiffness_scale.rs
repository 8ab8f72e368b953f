//! `fin_stiffness_scale`: a mismatch of the strip's bending stiffness `EI` (eq 3.14-3.15).
//! Table 4.2 prints the platinum electrode's modulus as 144e7 Pa, a hundred times below
//! bulk platinum, and hydration softens Nafion; docs/model.md keeps the printed value. The
//! stiffness sets the fin's natural frequency (near the 2 Hz drive, ch 4.6) and so the
//! amplitude and phase of its flapping.
//!
//! ```text
//! E_b -> f E_b,   E_g -> f E_g    =>   EI -> f EI,   omega_1 -> sqrt(f) omega_1
//! ```

use serde::{Deserialize, Serialize};

use super::coefficient_law::{default_factor, validate_factor};
use super::Effect;
use crate::dynamics::ModelConfig;
use crate::error::ModelError;

/// A factor on both moduli of the strip (eq 3.14).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FinStiffnessScale {
    /// Factor `f` on the Nafion and electrode moduli (dimensionless). Default 1 (no
    /// change).
    #[serde(default = "default_factor")]
    pub factor: f64,
}

impl Default for FinStiffnessScale {
    fn default() -> Self {
        Self {
            factor: default_factor(),
        }
    }
}

impl FinStiffnessScale {
    /// Checks the field; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        validate_factor(prefix, self.factor)
    }
}

impl Effect for FinStiffnessScale {
    fn name(&self) -> &str {
        "fin_stiffness_scale"
    }

    fn adjust_config(&self, config: &mut ModelConfig) {
        config.fin.nafion_modulus_pa *= self.factor;
        config.fin.electrode_modulus_pa *= self.factor;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_the_configuration() {
        let mut c = ModelConfig::default();
        let ei = c.fin.bending_stiffness_nm2();
        FinStiffnessScale { factor: 2.0 }.adjust_config(&mut c);
        assert!((c.fin.bending_stiffness_nm2() - 2.0 * ei).abs() < 1e-12 * ei);
    }
}
