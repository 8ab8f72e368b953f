//! Hydrodynamic coefficients: the fin's C_D/C_L fits (eq 4.17-4.18, mapped by eq 4.19)
//! and the head drag coefficient fit C_dh(V) (eq 4.20).
//!
//! Polynomials are stored in ascending powers so that a fitted table can be pasted in
//! directly. The defaults are the seed's fits with two printed typos resolved (see
//! docs/model.md): eq 4.18's linear term lost its `theta` and its cubic term its sign, and
//! eq 4.20's constant term carries a stray `V_h`.

use serde::{Deserialize, Serialize};

use crate::error::{require_positive, ModelError};

/// Coefficients of the resistive fin forces and the head drag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydroParams {
    /// Water density `rho_w`, kg/m^3. Default 1000.
    #[serde(default = "defaults::water_density_kg_m3")]
    pub water_density_kg_m3: f64,
    /// `C_D(theta)` of eq 4.17, ascending powers of the angle of attack in radians.
    /// Default `[0.1793, -0.3276, 5.2602, -7.3106, 3.8106]`.
    #[serde(default = "defaults::cd_poly")]
    pub cd_poly: Vec<f64>,
    /// `C_L(theta)` of eq 4.18 (typos resolved), ascending powers of the angle in radians.
    /// Default `[0.0035, 6.7958, -10.8746, 6.1386, -1.1744]`.
    #[serde(default = "defaults::cl_poly")]
    pub cl_poly: Vec<f64>,
    /// Largest angle of attack the fits were made for, radians (eq 4.17: 0 <= theta <= 0.9).
    /// Beyond it the coefficients are held at their value there (a flat plate past stall).
    /// Default 0.9.
    #[serde(default = "defaults::angle_max_rad")]
    pub angle_max_rad: f64,
    /// `C_dh(V)` of eq 4.20, ascending powers of the head speed in m/s (the printed
    /// factor 1e5 is folded in). Default `[0.3, -37.25, 2270, -63990, 664360]`.
    #[serde(default = "defaults::head_cd_poly")]
    pub head_cd_poly: Vec<f64>,
    /// Largest head speed the C_dh fit covers, m/s; above it C_dh is held. Default 0.02.
    #[serde(default = "defaults::head_speed_max_mps")]
    pub head_speed_max_mps: f64,
}

mod defaults {
    pub fn water_density_kg_m3() -> f64 {
        1000.0
    }
    pub fn cd_poly() -> Vec<f64> {
        vec![0.1793, -0.3276, 5.2602, -7.3106, 3.8106]
    }
    pub fn cl_poly() -> Vec<f64> {
        vec![0.0035, 6.7958, -10.8746, 6.1386, -1.1744]
    }
    pub fn angle_max_rad() -> f64 {
        0.9
    }
    pub fn head_cd_poly() -> Vec<f64> {
        // (6.6436 V^4 - 0.6399 V^3 + 0.0227 V^2 - 0.3725e-3 V + 0.003e-3) * 1e5.
        vec![0.3, -37.25, 2270.0, -63990.0, 664360.0]
    }
    pub fn head_speed_max_mps() -> f64 {
        0.02
    }
}

impl Default for HydroParams {
    fn default() -> Self {
        Self {
            water_density_kg_m3: defaults::water_density_kg_m3(),
            cd_poly: defaults::cd_poly(),
            cl_poly: defaults::cl_poly(),
            angle_max_rad: defaults::angle_max_rad(),
            head_cd_poly: defaults::head_cd_poly(),
            head_speed_max_mps: defaults::head_speed_max_mps(),
        }
    }
}

impl HydroParams {
    /// Checks every field's range; `prefix` is the field path for messages.
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_positive(
            &format!("{prefix}.water_density_kg_m3"),
            self.water_density_kg_m3,
        )?;
        require_positive(&format!("{prefix}.angle_max_rad"), self.angle_max_rad)?;
        require_positive(
            &format!("{prefix}.head_speed_max_mps"),
            self.head_speed_max_mps,
        )?;
        for (name, p) in [
            ("cd_poly", &self.cd_poly),
            ("cl_poly", &self.cl_poly),
            ("head_cd_poly", &self.head_cd_poly),
        ] {
            if p.is_empty() {
                return Err(ModelError::invalid(
                    format!("{prefix}.{name}"),
                    f64::NAN,
                    "needs at least one coefficient (ascending powers)",
                ));
            }
            if let Some(bad) = p.iter().find(|c| !c.is_finite()) {
                return Err(ModelError::invalid(
                    format!("{prefix}.{name}"),
                    *bad,
                    "coefficients must be finite",
                ));
            }
        }
        Ok(())
    }
}

/// Evaluates a polynomial given in ascending powers (Horner's rule); the fits share it.
pub use ipmc_fit::poly_eval;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_polynomials_are_the_seed_fits() {
        let h = HydroParams::default();
        let t: f64 = 0.5;
        // Eq 4.17 as printed.
        let cd = 3.8106 * t.powi(4) - 7.3106 * t.powi(3) + 5.2602 * t * t - 0.3276 * t + 0.1793;
        assert!((poly_eval(&h.cd_poly, t) - cd).abs() < 1e-12);
        // Eq 4.18 with the linear term's theta restored and the cubic sign corrected.
        let cl = -1.1744 * t.powi(4) + 6.1386 * t.powi(3) - 10.8746 * t * t + 6.7958 * t + 0.0035;
        assert!((poly_eval(&h.cl_poly, t) - cl).abs() < 1e-12);
        // Eq 4.20 at 0.01 m/s.
        let v: f64 = 0.01;
        let cdh = (6.6436 * v.powi(4) - 0.6399 * v.powi(3) + 0.0227 * v * v - 0.3725e-3 * v
            + 0.003e-3)
            * 1e5;
        assert!((poly_eval(&h.head_cd_poly, v) - cdh).abs() < 1e-12);
    }
}
