//! Mechanical constants of the IPMC fin (Tables 3.1, 3.5 and 4.2) and the derived bending
//! stiffness `EI` and mass per length `rho` of eq 3.13-3.15.
//!
//! The strip is a Nafion core of thickness `h_b` between two electrodes of thickness `h_g`.
//! `EI` is the composite section's: `E_b b h_b^3 / 12 + 2 E_g (b h_g^3 / 12 + b h_g d^2)`
//! with `d = (h_b + h_g)/2` the distance of each electrode's mid-plane from the neutral axis.
//! The seed calls `rho` "a combined density per unit length" without a formula; it is the
//! mass per length `b (rho_b h_b + 2 rho_g h_g)` (docs/model.md, eq 3.13).

use serde::{Deserialize, Serialize};

use crate::error::{require_non_negative, require_positive, ModelError};

/// The fin strip's geometry and materials.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FinParams {
    /// Free length `L`, m. Default 0.043 (Table 4.2).
    #[serde(default = "defaults::length_m")]
    pub length_m: f64,
    /// Width `b`, m. Default 0.011 (Table 4.2).
    #[serde(default = "defaults::width_m")]
    pub width_m: f64,
    /// Nafion thickness `h_b`, m. Default 0.00028 (Table 4.2).
    #[serde(default = "defaults::nafion_thickness_m")]
    pub nafion_thickness_m: f64,
    /// Thickness `h_g` of each electrode, m. Default 2e-6 (Table 4.2).
    #[serde(default = "defaults::electrode_thickness_m")]
    pub electrode_thickness_m: f64,
    /// Nafion density, kg/m^3. Default 2600 (Table 4.2).
    #[serde(default = "defaults::nafion_density_kg_m3")]
    pub nafion_density_kg_m3: f64,
    /// Electrode density, kg/m^3. Default 21500 (platinum, Table 4.2).
    #[serde(default = "defaults::electrode_density_kg_m3")]
    pub electrode_density_kg_m3: f64,
    /// Nafion Young's modulus `E_b`, Pa. Default 5e7 (Table 4.2).
    #[serde(default = "defaults::nafion_modulus_pa")]
    pub nafion_modulus_pa: f64,
    /// Electrode Young's modulus `E_g`, Pa. Default 1.44e9 (Table 4.2 as printed).
    #[serde(default = "defaults::electrode_modulus_pa")]
    pub electrode_modulus_pa: f64,
    /// Kelvin-Voigt internal damping time `eta / E`, seconds: the bending stress carries a
    /// term `EI * eta/E * curvature rate`, i.e. a damping matrix `D = internal_damping_s K`.
    /// It models a viscoelastic loss of the strip for a user who has measured one (a loss
    /// factor `omega eta/E` at the drive frequency). Default 0: the seed's beam has no
    /// structural damping, no measured value is cited, and the solver does not need it
    /// (docs/model.md, "Internal damping").
    #[serde(default = "defaults::internal_damping_s")]
    pub internal_damping_s: f64,
}

mod defaults {
    pub fn length_m() -> f64 {
        0.043
    }
    pub fn width_m() -> f64 {
        0.011
    }
    pub fn nafion_thickness_m() -> f64 {
        0.00028
    }
    pub fn electrode_thickness_m() -> f64 {
        2e-6
    }
    pub fn nafion_density_kg_m3() -> f64 {
        2600.0
    }
    pub fn electrode_density_kg_m3() -> f64 {
        21500.0
    }
    pub fn nafion_modulus_pa() -> f64 {
        5e7
    }
    pub fn electrode_modulus_pa() -> f64 {
        144e7
    }
    pub fn internal_damping_s() -> f64 {
        0.0
    }
}

impl Default for FinParams {
    fn default() -> Self {
        Self::table_4_2()
    }
}

impl FinParams {
    /// The vehicle's fin (Table 4.2).
    pub fn table_4_2() -> Self {
        Self {
            length_m: defaults::length_m(),
            width_m: defaults::width_m(),
            nafion_thickness_m: defaults::nafion_thickness_m(),
            electrode_thickness_m: defaults::electrode_thickness_m(),
            nafion_density_kg_m3: defaults::nafion_density_kg_m3(),
            electrode_density_kg_m3: defaults::electrode_density_kg_m3(),
            nafion_modulus_pa: defaults::nafion_modulus_pa(),
            electrode_modulus_pa: defaults::electrode_modulus_pa(),
            internal_damping_s: defaults::internal_damping_s(),
        }
    }

    /// The 4.5 cm gold-electrode bench strip of chapter 3 (Table 3.1).
    pub fn table_3_1() -> Self {
        Self {
            length_m: 0.045,
            width_m: 0.005,
            nafion_thickness_m: 0.00028,
            electrode_thickness_m: 2e-6,
            nafion_density_kg_m3: 2600.0,
            electrode_density_kg_m3: 19300.0,
            nafion_modulus_pa: 5e7,
            electrode_modulus_pa: 71e9,
            internal_damping_s: defaults::internal_damping_s(),
        }
    }

    /// The 1 cm platinum strip of ch 3.5 (Table 3.5).
    pub fn table_3_5() -> Self {
        Self {
            length_m: 0.01,
            width_m: 0.004,
            nafion_thickness_m: 0.0002,
            electrode_thickness_m: 7e-6,
            nafion_density_kg_m3: 2600.0,
            electrode_density_kg_m3: 21500.0,
            nafion_modulus_pa: 5e7,
            electrode_modulus_pa: 169e9,
            internal_damping_s: defaults::internal_damping_s(),
        }
    }

    /// Bending stiffness `EI` of the composite section, N m^2.
    pub fn bending_stiffness_nm2(&self) -> f64 {
        let b = self.width_m;
        let hb = self.nafion_thickness_m;
        let hg = self.electrode_thickness_m;
        let d = 0.5 * (hb + hg);
        self.nafion_modulus_pa * b * hb.powi(3) / 12.0
            + 2.0 * self.electrode_modulus_pa * (b * hg.powi(3) / 12.0 + b * hg * d * d)
    }

    /// Mass per unit length `rho` of eq 3.13, kg/m.
    pub fn mass_per_length_kg_m(&self) -> f64 {
        self.width_m
            * (self.nafion_density_kg_m3 * self.nafion_thickness_m
                + 2.0 * self.electrode_density_kg_m3 * self.electrode_thickness_m)
    }

    /// First cantilever bending frequency in vacuum, Hz (Euler-Bernoulli, `1.8751^2`).
    pub fn first_mode_hz(&self) -> f64 {
        let beta = 1.875_104_068_711_961;
        beta * beta / (2.0 * std::f64::consts::PI)
            * (self.bending_stiffness_nm2() / (self.mass_per_length_kg_m() * self.length_m.powi(4)))
                .sqrt()
    }

    /// Checks every field's physical range; `prefix` is the field path for messages.
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_positive(&format!("{prefix}.length_m"), self.length_m)?;
        require_positive(&format!("{prefix}.width_m"), self.width_m)?;
        require_positive(
            &format!("{prefix}.nafion_thickness_m"),
            self.nafion_thickness_m,
        )?;
        require_non_negative(
            &format!("{prefix}.electrode_thickness_m"),
            self.electrode_thickness_m,
        )?;
        require_positive(
            &format!("{prefix}.nafion_density_kg_m3"),
            self.nafion_density_kg_m3,
        )?;
        require_non_negative(
            &format!("{prefix}.electrode_density_kg_m3"),
            self.electrode_density_kg_m3,
        )?;
        require_positive(
            &format!("{prefix}.nafion_modulus_pa"),
            self.nafion_modulus_pa,
        )?;
        require_non_negative(
            &format!("{prefix}.electrode_modulus_pa"),
            self.electrode_modulus_pa,
        )?;
        require_non_negative(
            &format!("{prefix}.internal_damping_s"),
            self.internal_damping_s,
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_4_2_section_properties() {
        let f = FinParams::table_4_2();
        // Nafion core: 5e7 * 0.011 * 0.00028^3 / 12 = 1.0061e-6 N m^2; electrodes 1.2597e-6
        // (docs/model.md once printed the sum as 2.270e-6).
        let ei = f.bending_stiffness_nm2();
        assert!((ei - 2.2658e-6).abs() < 0.00005e-6, "{ei}");
        // 0.011 * (2600 * 0.00028 + 2 * 21500 * 2e-6) = 8.954e-3 kg/m.
        assert!((f.mass_per_length_kg_m() - 8.954e-3).abs() < 1e-6);
    }
}
