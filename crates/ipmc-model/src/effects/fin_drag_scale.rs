//! `fin_drag_scale`: a mismatch of the fin's resistive force coefficients. The seed takes
//! `C_D(theta)` and `C_L(theta)` from 2-D CFD of a rigid plate (eq 4.17-4.18) and maps
//! them to `C_n`, `C_t` (eq 4.19); a flexible strip of aspect ratio 4 with tip vortices
//! sees other values.
//!
//! ```text
//! C_D(theta) -> f C_D(theta),   C_L(theta) -> f C_L(theta)    =>   C_n, C_t -> f C_n, f C_t
//! ```
//!
//! so both the thrust-producing normal force (eq 4.11) and the skin friction (eq 4.10)
//! scale together.

use serde::{Deserialize, Serialize};

use super::coefficient_law::{default_factor, scale, validate_factor};
use super::Effect;
use crate::dynamics::ModelConfig;
use crate::error::ModelError;

/// A factor on the fin's drag and lift coefficients (eq 4.17-4.19).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FinDragScale {
    /// Factor `f` on `C_D` and `C_L` (dimensionless). Default 1 (no change).
    #[serde(default = "default_factor")]
    pub factor: f64,
}

impl Default for FinDragScale {
    fn default() -> Self {
        Self {
            factor: default_factor(),
        }
    }
}

impl FinDragScale {
    /// Checks the field; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        validate_factor(prefix, self.factor)
    }
}

impl Effect for FinDragScale {
    fn name(&self) -> &str {
        "fin_drag_scale"
    }

    fn adjust_config(&self, config: &mut ModelConfig) {
        scale(&mut config.hydro.cd_poly, self.factor);
        scale(&mut config.hydro.cl_poly, self.factor);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_the_configuration() {
        let mut c = ModelConfig::default();
        let before = c.hydro.cd_poly[2];
        FinDragScale { factor: 1.5 }.adjust_config(&mut c);
        assert!((c.hydro.cd_poly[2] - 1.5 * before).abs() < 1e-12);
        assert!((c.hydro.cl_poly[1] - 1.5 * 6.7958).abs() < 1e-12);
    }
}
