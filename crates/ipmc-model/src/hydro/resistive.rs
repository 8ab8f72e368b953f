//! Resistive fin forces per unit length (eq 4.10-4.11).
//!
//! An element of the fin moving with velocity `r'` through still water feels
//! `dF = -1/2 rho_w b (C_t r'_par |r'_par| t + C_n r'_perp |r'_perp| n) ds`, where `t` and
//! `n` are the unit tangent and normal of the deformed axis and the coefficients depend on
//! the local angle of attack `theta = atan(|r'_perp| / |r'_par|)`. The seed's eq 4.10
//! names the width `b` in its text but not in the formula: force per length needs it
//! (docs/model.md, "eq 4.10").
//!
//! The absolute values are smoothed, `|x| -> sqrt(x^2 + eps^2)` with
//! `eps =` [`SMOOTH_SPEED_MPS`] (0.1 mm/s, against fin speeds of centimetres per second):
//! `x |x|` and the angle of attack then have no kink when a velocity component changes
//! sign, which happens at every stroke and would otherwise throttle the integrator.

use super::FinCoefficients;
use crate::math::{perp, Vec2};

/// The speed below which the resistive law's absolute values are rounded, m/s.
pub const SMOOTH_SPEED_MPS: f64 = 1e-4;

/// The resistive force per unit length on a fin point, N/m.
#[inline]
pub fn resistive_force(
    coefficients: &FinCoefficients,
    water_density_kg_m3: f64,
    width_m: f64,
    velocity: Vec2,
    tangent: Vec2,
) -> Vec2 {
    let normal = perp(tangent);
    let vt = velocity.dot(&tangent);
    let vn = velocity.dot(&normal);
    let e2 = SMOOTH_SPEED_MPS * SMOOTH_SPEED_MPS;
    let at = (vt * vt + e2).sqrt();
    let an = (vn * vn + e2).sqrt();
    let theta = an.atan2(at);
    let c = coefficients.at(theta);
    -0.5 * water_density_kg_m3
        * width_m
        * (c.tangential * vt * at * tangent + c.normal * vn * an * normal)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::HydroParams;

    #[test]
    fn force_opposes_motion_and_scales_quadratically() {
        let c = FinCoefficients::new(&HydroParams::default());
        let t = Vec2::new(1.0, 0.0);
        for v in [
            Vec2::new(0.01, 0.0),
            Vec2::new(0.0, 0.02),
            Vec2::new(0.01, -0.03),
        ] {
            let f = resistive_force(&c, 1000.0, 0.011, v, t);
            assert!(f.dot(&v) < 0.0, "{f} against {v}");
            // Quadratic above the smoothing speed: within 3 % at 1 cm/s. (Along the axis the
            // rounded angle of attack, eps/|v| = 0.01 rad, shifts C_t by about 2 %.)
            let f2 = resistive_force(&c, 1000.0, 0.011, 2.0 * v, t);
            assert!(
                (f2 - 4.0 * f).norm() < 3e-2 * f2.norm(),
                "{f2} vs {}",
                4.0 * f
            );
        }
        // Pure normal motion at 0.02 m/s: 1/2 1000 0.011 C_n(pi/2) 0.02^2.
        let f = resistive_force(&c, 1000.0, 0.011, Vec2::new(0.0, 0.02), t);
        let cn = c.at(std::f64::consts::FRAC_PI_2).normal;
        assert!((f.y + 0.5 * 1000.0 * 0.011 * cn * 4e-4).abs() < 1e-3 * f.y.abs());
    }
}
