//! `added_mass`: the water the fin drags along when it accelerates normal to itself. The
//! seed's fin forces (eq 4.10-4.11) are purely resistive; a plate of height `b` (the
//! strip's width) moving normal to its face carries the fluid of a circular cylinder of
//! diameter `b` with it, the classic potential-flow added mass per unit length
//!
//! ```text
//! m_a = C_a rho_w pi b^2 / 4
//! ```
//!
//! For the 11 mm strip of Table 4.2 in water that is 0.095 kg/m, ten times the strip's own
//! 0.009 kg/m: it lowers the fin's natural frequency and changes the phase of its bending
//! against the drive. The model adds `m_a (n . J)^T (n . J)` to the mass matrix at every
//! quadrature point and the matching velocity-product term (see `dynamics::model`), so the
//! kinetic energy of the entrained water enters the Lagrange equations consistently.
//! `C_a` = 1 is the potential-flow value; finite aspect ratio and viscosity make it smaller.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::{Effect, FinPointTerms};
use crate::beam::PointKinematics;
use crate::dynamics::{Medium, ModelConfig};
use crate::error::{require_non_negative, ModelError};

fn default_coefficient() -> f64 {
    1.0
}

/// Normal added mass of the fin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AddedMass {
    /// Added-mass coefficient `C_a` (dimensionless) on the potential-flow value
    /// `rho_w pi b^2 / 4`. Default 1.
    #[serde(default = "default_coefficient")]
    pub coefficient: f64,
    /// Density of the entrained fluid, kg/m^3. Default: the model's medium
    /// (`model.hydro.water_density_kg_m3` in water, 0 in air, where the 1.1e-4 kg/m of
    /// entrained air is 1 % of the strip's mass and is neglected). Set it to study the
    /// inertia of the fluid alone, without its drag (a model in air with the water's
    /// density is the conservative system of the energetics tests).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fluid_density_kg_m3: Option<f64>,
}

impl Default for AddedMass {
    fn default() -> Self {
        Self {
            coefficient: default_coefficient(),
            fluid_density_kg_m3: None,
        }
    }
}

impl AddedMass {
    /// Checks the field; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_non_negative(&format!("{prefix}.coefficient"), self.coefficient)?;
        if let Some(rho) = self.fluid_density_kg_m3 {
            require_non_negative(&format!("{prefix}.fluid_density_kg_m3"), rho)?;
        }
        Ok(())
    }

    /// The added mass per unit length for `model`, kg/m (0 in air, where the fluid's
    /// density is negligible).
    pub fn per_length_kg_m(&self, model: &ModelConfig) -> f64 {
        let rho = self.fluid_density_kg_m3.unwrap_or(match model.medium() {
            Medium::Air => 0.0,
            Medium::Water => model.hydro.water_density_kg_m3,
        });
        let b = model.fin.width_m;
        self.coefficient * rho * std::f64::consts::PI * b * b / 4.0
    }

    /// The effect for `model`.
    pub fn build(&self, model: &ModelConfig) -> Arc<dyn Effect> {
        Arc::new(Entrained {
            kg_per_m: self.per_length_kg_m(model),
        })
    }
}

#[derive(Debug, Clone, Copy)]
struct Entrained {
    kg_per_m: f64,
}

impl Effect for Entrained {
    fn name(&self) -> &str {
        "added_mass"
    }

    fn fin_point(&self, _t_s: f64, _point: &PointKinematics, terms: &mut FinPointTerms) {
        terms.normal_added_mass_kg_m += self.kg_per_m;
    }

    fn uses_fin_points(&self) -> bool {
        self.kg_per_m != 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn potential_flow_value_for_table_4_2() {
        let m = AddedMass::default().per_length_kg_m(&ModelConfig::default());
        // rho pi b^2 / 4 with b = 0.011 m.
        assert!((m - 1000.0 * std::f64::consts::PI * 0.011 * 0.011 / 4.0).abs() < 1e-12);
        assert!((m - 0.0950).abs() < 1e-4);
        let air = crate::dynamics::Preset::BenchStrip.config();
        assert_eq!(AddedMass::default().per_length_kg_m(&air), 0.0);
    }
}
