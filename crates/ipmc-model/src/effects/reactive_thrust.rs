//! `reactive_thrust`: Lighthill's elongated-body thrust, the reaction of the water that the
//! fin's trailing edge sheds with lateral momentum (Lighthill 1971, "Large-amplitude
//! elongated-body theory of fish locomotion", Proc. R. Soc. B 179). The seed's resistive
//! forces (eq 4.10-4.11) have no such term.
//!
//! At the trailing edge, with `tau` the unit tangent of the deformed fin pointing towards
//! the tip, `n` the normal (`tau` turned +90 degrees), `u = v . tau` and `w = v . n` the
//! tangential and normal components of the tip's velocity relative to the still water and
//! `m` the added mass per length there, the reactive force on the fin is
//!
//! ```text
//! F = C_r m (w u n - w^2 tau / 2),   m = rho_w pi b^2 / 4
//! ```
//!
//! The `-w^2 tau / 2` term points from tip to root, forwards: its mean is the thrust
//! `m <w^2> / 2` of slender-body theory; the `w u n` term is the lateral recoil (with
//! `u ~ -U` on a swimming body it gives the `-U m w h'` correction of Lighthill's
//! small-amplitude thrust `m [w h_t - w^2/2]`). The distributed part of the theory (the
//! rate of change of the fluid's lateral momentum along the fin) is the `added_mass`
//! effect. The force is applied at the quadrature point nearest the tip (the last
//! Gauss-Legendre point of the last element, at 93 % of its length for the default four
//! points), where the kinematics of a point are available. `C_r` scales the whole term
//! (1 = slender-body theory; a stubby fin of aspect ratio 4 sheds less).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::{Effect, FinPointTerms};
use crate::beam::PointKinematics;
use crate::dynamics::{Medium, ModelConfig};
use crate::error::{require_non_negative, ModelError};
use crate::math::{gauss_legendre_unit, perp};

fn default_coefficient() -> f64 {
    1.0
}

/// Lighthill's reactive force at the fin's trailing edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReactiveThrust {
    /// Scale `C_r` (dimensionless) of the slender-body force. Default 1.
    #[serde(default = "default_coefficient")]
    pub coefficient: f64,
}

impl Default for ReactiveThrust {
    fn default() -> Self {
        Self {
            coefficient: default_coefficient(),
        }
    }
}

impl ReactiveThrust {
    /// Checks the field; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_non_negative(&format!("{prefix}.coefficient"), self.coefficient)
    }

    /// The effect for `model`.
    pub fn build(&self, model: &ModelConfig) -> Arc<dyn Effect> {
        let n = model.elements.max(1);
        let l = model.fin.length_m;
        let le = l / n as f64;
        let (xi, _) = gauss_legendre_unit(model.gauss_points);
        let xi_last = xi.iter().cloned().fold(0.0, f64::max);
        let b = model.fin.width_m;
        let m = match model.medium() {
            Medium::Air => 0.0,
            Medium::Water => model.hydro.water_density_kg_m3 * std::f64::consts::PI * b * b / 4.0,
        };
        Arc::new(TrailingEdge {
            scaled_mass_kg_m: self.coefficient * m,
            element: n - 1,
            arc_m: (n - 1) as f64 * le + xi_last * le,
            tolerance_m: 1e-9 * l.max(1e-3),
        })
    }
}

/// The tail force applied at the last quadrature point.
#[derive(Debug, Clone, Copy)]
struct TrailingEdge {
    scaled_mass_kg_m: f64,
    element: usize,
    arc_m: f64,
    tolerance_m: f64,
}

impl TrailingEdge {
    /// The force of the trailing edge moving with `velocity`, tangent `tangent`, N.
    fn force(&self, velocity: crate::math::Vec2, tangent: crate::math::Vec2) -> crate::math::Vec2 {
        let n = perp(tangent);
        let u = velocity.dot(&tangent);
        let w = velocity.dot(&n);
        self.scaled_mass_kg_m * (w * u * n - 0.5 * w * w * tangent)
    }
}

impl Effect for TrailingEdge {
    fn name(&self) -> &str {
        "reactive_thrust"
    }

    fn fin_point(&self, _t_s: f64, p: &PointKinematics, terms: &mut FinPointTerms) {
        if p.element != self.element || (p.arc_m - self.arc_m).abs() > self.tolerance_m {
            return;
        }
        // A point force F at this point is the force per length F / dx of its weight.
        if p.weight_m > 0.0 {
            terms.force_n_per_m += self.force(p.velocity, p.tangent) / p.weight_m;
        }
    }

    fn uses_fin_points(&self) -> bool {
        self.scaled_mass_kg_m != 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;

    #[test]
    fn lateral_flapping_pushes_towards_the_root() {
        let e = TrailingEdge {
            scaled_mass_kg_m: 0.1,
            element: 1,
            arc_m: 0.04,
            tolerance_m: 1e-9,
        };
        // Fin pointing backwards (-x) behind a head swimming towards +x at 10 mm/s, the
        // tip sweeping sideways at 50 mm/s.
        let tangent = Vec2::new(-1.0, 0.0);
        let v = Vec2::new(0.01, 0.05);
        let f = e.force(v, tangent);
        // n = perp(tau) = (0, -1): w = -0.05, u = -0.01.
        // F = m (w u n - w^2/2 tau) = 0.1 (0.0005 (0, -1) - 0.00125 (-1, 0)).
        assert!((f.x - 0.1 * 0.00125).abs() < 1e-15, "{f:?}");
        assert!((f.y + 0.1 * 0.0005).abs() < 1e-15);
        // Thrust (+x, towards the head) whatever the sweep's sign.
        assert!(e.force(Vec2::new(0.01, -0.05), tangent).x > 0.0);
    }

    #[test]
    fn acts_only_at_the_last_quadrature_point() {
        let model = ModelConfig::default();
        let eff = ReactiveThrust::default().build(&model);
        let (xi, _) = gauss_legendre_unit(4);
        let le = model.fin.length_m / 2.0;
        let mut hits = 0;
        for element in 0..2 {
            for x in &xi {
                let p = PointKinematics {
                    element,
                    weight_m: 0.1 * le,
                    arc_m: element as f64 * le + x * le,
                    position: Vec2::zeros(),
                    velocity: Vec2::new(0.0, 0.05),
                    tangent: Vec2::new(-1.0, 0.0),
                    convective_accel: Vec2::zeros(),
                };
                let mut t = FinPointTerms::default();
                eff.fin_point(0.0, &p, &mut t);
                if t.force_n_per_m != Vec2::zeros() {
                    hits += 1;
                }
            }
        }
        assert_eq!(hits, 1);
    }
}
