//! The rigid head of the vehicle (Tables 4.1 and 4.4) and the two values the seed leaves
//! out: the head's yaw inertia and the fin's attachment offset.
//!
//! Both are derived from the tabulated box (length `L`, width `w`) unless given: the yaw
//! inertia of a uniform box, `m (L^2 + w^2) / 12`, and the fin clamped at the rear face,
//! `r_o = L / 2` behind the centre of mass (docs/model.md, Table 4.1).

use serde::{Deserialize, Serialize};

use crate::error::{require_non_negative, require_positive, ModelError};

/// The head's dimensions and inertia.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadParams {
    /// Length along the swimming direction, m. Default 0.070 (Table 4.1).
    #[serde(default = "defaults::length_m")]
    pub length_m: f64,
    /// Height, m. Default 0.023 (Table 4.1).
    #[serde(default = "defaults::height_m")]
    pub height_m: f64,
    /// Width, m. Default 0.028 (Table 4.1).
    #[serde(default = "defaults::width_m")]
    pub width_m: f64,
    /// Mass `m_h`, kg. Default 0.020 (Table 4.1).
    #[serde(default = "defaults::mass_kg")]
    pub mass_kg: f64,
    /// Wetted surface area `S` of eq 4.14, m^2. Default 2.571e-3 (Table 4.1).
    #[serde(default = "defaults::wetted_area_m2")]
    pub wetted_area_m2: f64,
    /// Yaw inertia `I_h` about the centre of mass, kg m^2. Default: uniform box,
    /// `m (L^2 + w^2) / 12`.
    #[serde(default)]
    pub yaw_inertia_kgm2: Option<f64>,
    /// Distance `r_o` from the centre of mass back to the fin clamp, m. Default: `L / 2`.
    #[serde(default)]
    pub fin_offset_m: Option<f64>,
}

mod defaults {
    pub fn length_m() -> f64 {
        0.070
    }
    pub fn height_m() -> f64 {
        0.023
    }
    pub fn width_m() -> f64 {
        0.028
    }
    pub fn mass_kg() -> f64 {
        0.020
    }
    pub fn wetted_area_m2() -> f64 {
        2.571e-3
    }
}

impl Default for HeadParams {
    fn default() -> Self {
        Self::table_4_1()
    }
}

impl HeadParams {
    /// The tethered vehicle of ch 4.3 (Table 4.1).
    pub fn table_4_1() -> Self {
        Self {
            length_m: defaults::length_m(),
            height_m: defaults::height_m(),
            width_m: defaults::width_m(),
            mass_kg: defaults::mass_kg(),
            wetted_area_m2: defaults::wetted_area_m2(),
            yaw_inertia_kgm2: None,
            fin_offset_m: None,
        }
    }

    /// The autonomous vehicle of ch 4.5 (Table 4.4).
    pub fn table_4_4() -> Self {
        Self {
            length_m: 0.110,
            height_m: 0.050,
            width_m: 0.070,
            mass_kg: 0.070,
            wetted_area_m2: 4.91e-3,
            yaw_inertia_kgm2: None,
            fin_offset_m: None,
        }
    }

    /// Yaw inertia used by the model, kg m^2.
    pub fn yaw_inertia(&self) -> f64 {
        self.yaw_inertia_kgm2.unwrap_or(
            self.mass_kg * (self.length_m * self.length_m + self.width_m * self.width_m) / 12.0,
        )
    }

    /// Fin attachment offset used by the model, m.
    pub fn fin_offset(&self) -> f64 {
        self.fin_offset_m.unwrap_or(0.5 * self.length_m)
    }

    /// Checks every field's physical range; `prefix` is the field path for messages.
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_positive(&format!("{prefix}.length_m"), self.length_m)?;
        require_positive(&format!("{prefix}.height_m"), self.height_m)?;
        require_positive(&format!("{prefix}.width_m"), self.width_m)?;
        require_positive(&format!("{prefix}.mass_kg"), self.mass_kg)?;
        require_non_negative(&format!("{prefix}.wetted_area_m2"), self.wetted_area_m2)?;
        if let Some(i) = self.yaw_inertia_kgm2 {
            require_positive(&format!("{prefix}.yaw_inertia_kgm2"), i)?;
        }
        if let Some(r) = self.fin_offset_m {
            require_non_negative(&format!("{prefix}.fin_offset_m"), r)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_inertia_and_offset() {
        let h = HeadParams::table_4_1();
        // 0.02 * (0.07^2 + 0.028^2) / 12 = 9.473e-6 kg m^2.
        assert!((h.yaw_inertia() - 9.4733e-6).abs() < 1e-9);
        assert!((h.fin_offset() - 0.035).abs() < 1e-15);
    }
}
