//! Head drag (eq 4.14) with the speed-dependent coefficient `C_dh(V)` of eq 4.20.
//!
//! `F_d = -C_dh rho_w V |V| S / 2` acts at the head's centre of mass along its velocity
//! (the seed writes it without the sign; drag opposes motion). `C_dh` is evaluated at
//! `|V|` clamped to the fit's range.

use crate::math::Vec2;
use crate::params::{poly_eval, HydroParams};

/// The drag force on the head moving with `velocity`, N.
#[inline]
pub fn head_drag_force(params: &HydroParams, wetted_area_m2: f64, velocity: Vec2) -> Vec2 {
    let speed = velocity.norm();
    if speed == 0.0 {
        return Vec2::zeros();
    }
    let cdh = poly_eval(&params.head_cd_poly, speed.min(params.head_speed_max_mps)).max(0.0);
    -0.5 * cdh * params.water_density_kg_m3 * speed * wetted_area_m2 * velocity
}

/// `d F_d / d velocity` of [`head_drag_force`], N s/m: with `F = -1/2 rho S C(V) V v`,
/// `dF/dv = -1/2 rho S (C V I + (C / V + C'(V)) v v^T)`, where `C'` vanishes where the fit
/// is clamped (above its speed range or at zero).
pub fn head_drag_jacobian(
    params: &HydroParams,
    wetted_area_m2: f64,
    velocity: Vec2,
) -> crate::math::Mat2 {
    let speed = velocity.norm();
    if speed == 0.0 {
        return crate::math::Mat2::zeros();
    }
    let clamped = speed.min(params.head_speed_max_mps);
    let mut c = 0.0;
    let mut dc = 0.0;
    for k in params.head_cd_poly.iter().rev() {
        dc = dc * clamped + c;
        c = c * clamped + k;
    }
    if speed > params.head_speed_max_mps {
        dc = 0.0;
    }
    if c <= 0.0 {
        c = 0.0;
        dc = 0.0;
    }
    let k = -0.5 * params.water_density_kg_m3 * wetted_area_m2;
    k * (c * speed * crate::math::Mat2::identity()
        + (c / speed + dc) * velocity * velocity.transpose())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_drag_at_one_centimetre_per_second() {
        let p = HydroParams::default();
        let f = head_drag_force(&p, 2.571e-3, Vec2::new(0.01, 0.0));
        // C_dh(0.01) = 0.0971 by eq 4.20; F = 0.5 * 0.0971 * 1000 * 1e-4 * 2.571e-3.
        let expected = 0.5 * 0.09714 * 1000.0 * 1e-4 * 2.571e-3;
        assert!((f.x + expected).abs() < 1e-3 * expected, "{}", f.x);
        assert_eq!(f.y, 0.0);
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let p = HydroParams::default();
        for v in [
            Vec2::new(0.01, 0.0),
            Vec2::new(0.007, -0.004),
            Vec2::new(0.3, 0.2),
        ] {
            let j = head_drag_jacobian(&p, 2.571e-3, v);
            for axis in 0..2 {
                let h = 1e-6;
                let mut dv = Vec2::zeros();
                dv[axis] = h;
                let fd = (head_drag_force(&p, 2.571e-3, v + dv)
                    - head_drag_force(&p, 2.571e-3, v - dv))
                    / (2.0 * h);
                let an = j.column(axis).into_owned();
                assert!(
                    (fd - an).norm() < 1e-6 * j.norm(),
                    "{v} {axis}: {fd} vs {an}"
                );
            }
        }
    }
}
