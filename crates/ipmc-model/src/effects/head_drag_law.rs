//! `head_drag_law`: the head's drag coefficient between eq 4.20's speed-dependent fit and a
//! speed-independent value. The seed's speed map (eq 5.3, fig 5.2-5.6) is matched within
//! 6 % from 2.5 to 4 V by a constant `C_dh` (docs/model.md, "Calibration"), not by eq 4.20,
//! whose `C_dh` rises from 0.097 at 10 mm/s to 0.3 at rest; this entry lets a fit decide how
//! much of each a record wants.
//!
//! ```text
//! C_dh,eff(V) = (1 - f) C_dh(V) + f C_const,   F_d = -C_dh,eff(|V_h|) rho_w |V_h| V_h S / 2
//! ```
//!
//! (eq 4.14 with the blended coefficient; `V` is held at the fit's top speed as for eq 4.20
//! alone). Both coefficients are non-negative and `0 <= f <= 1`, so the blend is a drag
//! that removes energy at every speed, as eq 4.20's does.

use serde::{Deserialize, Serialize};

use super::coefficient_law::blend_with_constant;
use super::Effect;
use crate::dynamics::ModelConfig;
use crate::error::{require_non_negative, ModelError};
use crate::params::{poly_eval, HydroParams};

/// The speed at which the default constant takes eq 4.20's value, m/s (the seed's towing
/// check of fig 4.15 is at this speed).
pub const CONSTANT_CDH_SPEED_MPS: f64 = 0.01;

fn default_fraction() -> f64 {
    1.0
}

/// Eq 4.20 at 10 mm/s: 0.09715.
fn default_constant_cdh() -> f64 {
    poly_eval(&HydroParams::default().head_cd_poly, CONSTANT_CDH_SPEED_MPS)
}

/// A blend of eq 4.20's `C_dh(V)` with a speed-independent coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadDragLaw {
    /// Weight `f` of the constant (dimensionless, 0 to 1): 0 keeps eq 4.20, 1 replaces it.
    /// Default 1.
    #[serde(default = "default_fraction")]
    pub fraction: f64,
    /// The speed-independent coefficient `C_const` (dimensionless). Default 0.09715, eq
    /// 4.20's value at 10 mm/s.
    #[serde(default = "default_constant_cdh")]
    pub constant_cdh: f64,
}

impl Default for HeadDragLaw {
    fn default() -> Self {
        Self {
            fraction: default_fraction(),
            constant_cdh: default_constant_cdh(),
        }
    }
}

impl HeadDragLaw {
    /// Checks the fields; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        if !(0.0..=1.0).contains(&self.fraction) {
            return Err(ModelError::invalid(
                format!("{prefix}.fraction"),
                self.fraction,
                "must be between 0 (eq 4.20) and 1 (the constant alone)",
            ));
        }
        require_non_negative(&format!("{prefix}.constant_cdh"), self.constant_cdh)
    }
}

impl Effect for HeadDragLaw {
    fn name(&self) -> &str {
        "head_drag_law"
    }

    fn adjust_config(&self, config: &mut ModelConfig) {
        blend_with_constant(
            &mut config.hydro.head_cd_poly,
            self.fraction,
            self.constant_cdh,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_constant_is_eq_4_20_at_ten_millimetres_per_second() {
        assert!((default_constant_cdh() - 0.09715).abs() < 5e-6);
        // At 10 mm/s every blend gives the same coefficient; at rest the constant lowers it.
        for f in [0.0, 0.4, 1.0] {
            let mut c = ModelConfig::default();
            HeadDragLaw {
                fraction: f,
                ..HeadDragLaw::default()
            }
            .adjust_config(&mut c);
            let at = |v| poly_eval(&c.hydro.head_cd_poly, v);
            assert!((at(0.01) - default_constant_cdh()).abs() < 1e-12);
            assert!((at(0.0) - (0.3 * (1.0 - f) + f * default_constant_cdh())).abs() < 1e-12);
        }
    }

    #[test]
    fn fraction_outside_zero_to_one_is_refused() {
        for f in [-0.1, 1.1, f64::NAN] {
            let e = HeadDragLaw {
                fraction: f,
                ..HeadDragLaw::default()
            };
            assert!(e.validate("effects[0]").is_err(), "{f}");
        }
        assert!(HeadDragLaw::default().validate("effects[0]").is_ok());
    }
}
