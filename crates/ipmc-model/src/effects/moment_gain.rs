//! `moment_gain`: a mismatch of the moment the strip produces per volt, the constant the
//! seed identifies least directly (Table 4.3's `K_u` bends the 4.3 cm fin by 7.8 rad at
//! 4 V; ipmc calibrates it by a factor of 0.0567, docs/model.md). A different strip, a
//! drier or wetter membrane, or a different counter-ion changes it.
//!
//! ```text
//! u_i = f K_u C (tau_u2 s + 1) / ((tau_Q s + 1)(tau_u s + 1)) V_i      (eq 2.6 scaled)
//! ```
//!
//! applied through `model.moment_scale`, which multiplies `b_0` and `b_1` of eq 2.10.

use serde::{Deserialize, Serialize};

use super::coefficient_law::{default_factor, validate_factor};
use super::Effect;
use crate::dynamics::ModelConfig;
use crate::error::ModelError;

/// A factor on the moment path `K_u` of every element.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MomentGain {
    /// Factor `f` on the moment per charge (dimensionless). Default 1 (no change).
    #[serde(default = "default_factor")]
    pub factor: f64,
}

impl Default for MomentGain {
    fn default() -> Self {
        Self {
            factor: default_factor(),
        }
    }
}

impl MomentGain {
    /// Checks the field; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        validate_factor(prefix, self.factor)
    }
}

impl Effect for MomentGain {
    fn name(&self) -> &str {
        "moment_gain"
    }

    fn adjust_config(&self, config: &mut ModelConfig) {
        config.moment_scale *= self.factor;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_the_configuration() {
        let mut c = ModelConfig::default();
        MomentGain { factor: 0.8 }.adjust_config(&mut c);
        assert!((c.moment_scale - 0.8).abs() < 1e-15);
        assert!(MomentGain { factor: 0.0 }.validate("effects[0]").is_err());
    }
}
