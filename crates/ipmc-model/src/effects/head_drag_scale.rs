//! `head_drag_scale`: a mismatch of the head's drag coefficient `C_dh(V)` of eq 4.20. The
//! seed fits it to a 3-D CFD of half a head (ch 4.3.3) and checks one speed in a towing
//! tank (fig 4.15-4.16, with error bars); the LEDs, the tether clamp and a rough print
//! surface add drag.
//!
//! ```text
//! F_d = -f C_dh(|V_h|) rho_w |V_h| V_h S / 2        (eq 4.14 scaled)
//! ```

use serde::{Deserialize, Serialize};

use super::coefficient_law::{default_factor, scale, validate_factor};
use super::Effect;
use crate::dynamics::ModelConfig;
use crate::error::ModelError;

/// A factor on the head's drag coefficient (eq 4.20).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadDragScale {
    /// Factor `f` on `C_dh` (dimensionless). Default 1 (no change).
    #[serde(default = "default_factor")]
    pub factor: f64,
}

impl Default for HeadDragScale {
    fn default() -> Self {
        Self {
            factor: default_factor(),
        }
    }
}

impl HeadDragScale {
    /// Checks the field; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        validate_factor(prefix, self.factor)
    }
}

impl Effect for HeadDragScale {
    fn name(&self) -> &str {
        "head_drag_scale"
    }

    fn adjust_config(&self, config: &mut ModelConfig) {
        scale(&mut config.hydro.head_cd_poly, self.factor);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_the_configuration() {
        let mut c = ModelConfig::default();
        HeadDragScale { factor: 2.0 }.adjust_config(&mut c);
        assert!((c.hydro.head_cd_poly[0] - 0.6).abs() < 1e-12);
    }
}
