//! The model-form mismatch world: the same seed vehicle simulated by a model that differs
//! from ipmc's defaults the way any real tank differs from any model, so that "real"
//! records are not produced by the model the diagnosis fits:
//!
//! - another discretization: `n = 3` finite elements instead of 2 (ch 4.4);
//! - another quadrature: 3 Gauss-Legendre points per element instead of 4 (eq 3.13, 4.13);
//! - the fin's Kelvin-Voigt internal damping on (`eta/E` = 0.002 s; the default model has
//!   none, the seed's undamped beam);
//! - `K_u` (eq 2.6) and the head's drag (eq 4.20) off by a few percent, drawn per session
//!   (uniform in +-6 % and +-8 %);
//! - a head drag law variant: `C_dh(V)` halfway between eq 4.20 and its value at 10 mm/s
//!   held constant (the drag law docs/model.md finds closer to the speed map).
//!
//! A session of that world is a baseline record (no effect) and a record with the effect,
//! under the same conditions; the diagnosis calibrates on the baseline first.

use crate::measure::SplitMix64;
use ipmc_model::dynamics::ModelConfig;
use ipmc_model::params::poly_eval;

/// One draw of the mismatch world.
#[derive(Debug, Clone, PartialEq)]
pub struct MismatchWorld {
    /// `K_u` factor.
    pub k_u_factor: f64,
    /// Head drag factor.
    pub head_drag_factor: f64,
}

/// The mismatch world's Kelvin-Voigt damping time `eta/E`, s (the default model has 0).
const WORLD_INTERNAL_DAMPING_S: f64 = 0.002;

impl MismatchWorld {
    /// Draws the world's factors.
    pub fn draw(rng: &mut SplitMix64) -> Self {
        Self {
            k_u_factor: 1.0 + 0.06 * (2.0 * rng.uniform() - 1.0),
            head_drag_factor: 1.0 + 0.08 * (2.0 * rng.uniform() - 1.0),
        }
    }

    /// The world's model, from ipmc's default `base`.
    pub fn model(&self, base: &ModelConfig) -> ModelConfig {
        let mut m = base.clone();
        m.elements = 3;
        m.gauss_points = 3;
        // A form the catalog cannot express: the fin's Kelvin-Voigt loss, which the default
        // model no longer has (the former default eta/E = 0.002 s, docs/model.md).
        m.fin.internal_damping_s = WORLD_INTERNAL_DAMPING_S;
        m.electrical.k_u_nm_per_c *= self.k_u_factor;
        let c10 = poly_eval(&m.hydro.head_cd_poly, 0.01);
        let poly: Vec<f64> = m
            .hydro
            .head_cd_poly
            .iter()
            .enumerate()
            .map(|(i, c)| self.head_drag_factor * (0.5 * c + if i == 0 { 0.5 * c10 } else { 0.0 }))
            .collect();
        m.hydro.head_cd_poly = poly;
        m
    }

    /// A one-line description.
    pub fn describe(&self) -> String {
        format!(
            "n = 3, 3 Gauss points, internal damping {WORLD_INTERNAL_DAMPING_S} s, K_u x {:.3}, \
             C_dh x {:.3} (blended law)",
            self.k_u_factor, self.head_drag_factor
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_world_differs_in_form_and_by_a_few_percent() {
        let base = ModelConfig::default();
        let w = MismatchWorld::draw(&mut SplitMix64::new(1));
        assert!((w.k_u_factor - 1.0).abs() <= 0.06 && (w.head_drag_factor - 1.0).abs() <= 0.08);
        let m = w.model(&base);
        assert!(m.validate().is_ok());
        assert_eq!((m.elements, m.gauss_points), (3, 3));
        // The fin's internal damping differs from the default model's (none).
        assert_eq!(base.fin.internal_damping_s, 0.0);
        assert!(m.fin.internal_damping_s > 0.0);
        // At 10 mm/s the blended law is the factor times eq 4.20; at 5 mm/s it is between
        // eq 4.20 and the 10 mm/s value.
        let c = |p: &[f64], v| poly_eval(p, v);
        let (a, b) = (
            c(&base.hydro.head_cd_poly, 0.01),
            c(&m.hydro.head_cd_poly, 0.01),
        );
        assert!((b / a - w.head_drag_factor).abs() < 1e-12);
        let lo = c(&base.hydro.head_cd_poly, 0.005);
        let mid = c(&m.hydro.head_cd_poly, 0.005) / w.head_drag_factor;
        assert!((mid - 0.5 * (lo + a)).abs() < 1e-12);
    }
}
