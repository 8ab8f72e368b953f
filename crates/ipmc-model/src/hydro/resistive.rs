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
//! The coefficients are read from their table by the ratio `|r'_perp| / (|r'_perp| +
//! |r'_par|)`, a monotonic function of the angle of attack (`hydro::coefficient_table`).

use super::FinCoefficients;
use crate::math::{perp, Vec2};

/// The speed below which the resistive law's absolute values are rounded, m/s.
pub const SMOOTH_SPEED_MPS: f64 = 1e-4;

/// The flow at a fin point in the point's own axes.
struct Flow {
    /// The unit normal of the deformed axis.
    normal: Vec2,
    /// Velocity along the tangent and along the normal, m/s.
    vt: f64,
    vn: f64,
    /// Their smoothed absolute values, m/s.
    at: f64,
    an: f64,
}

impl Flow {
    #[inline]
    fn new(velocity: Vec2, tangent: Vec2) -> Self {
        let normal = perp(tangent);
        let vt = velocity.dot(&tangent);
        let vn = velocity.dot(&normal);
        let e2 = SMOOTH_SPEED_MPS * SMOOTH_SPEED_MPS;
        Self {
            normal,
            vt,
            vn,
            at: (vt * vt + e2).sqrt(),
            an: (vn * vn + e2).sqrt(),
        }
    }
}

/// The resistive force per unit length on a fin point, N/m.
#[inline]
pub fn resistive_force(
    coefficients: &FinCoefficients,
    water_density_kg_m3: f64,
    width_m: f64,
    velocity: Vec2,
    tangent: Vec2,
) -> Vec2 {
    let Flow {
        normal,
        vt,
        vn,
        at,
        an,
    } = Flow::new(velocity, tangent);
    // The angle of attack `atan2(an, at)` enters through the ratio `an / (an + at)`, the
    // variable of the coefficient table.
    let c = coefficients.at_ratio(an / (an + at));
    -0.5 * water_density_kg_m3
        * width_m
        * (c.tangential * vt * at * tangent + c.normal * vn * an * normal)
}

/// The resistive force of [`resistive_force`] with its derivatives, for the analytic
/// Jacobian of the vehicle model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResistiveJacobian {
    /// The force per unit length, N/m (the same value as [`resistive_force`]).
    pub force: Vec2,
    /// `d force / d velocity`, N s/m^2.
    pub d_velocity: crate::math::Mat2,
    /// `d force / d tau` for a rotation of the tangent by `tau` (the tangent moving along
    /// the normal, `dt = tau n`), N/m per radian.
    pub d_turn: Vec2,
}

/// [`resistive_force`] and its derivatives with respect to the point's velocity and to a
/// turn of its tangent.
pub fn resistive_force_jacobian(
    coefficients: &FinCoefficients,
    water_density_kg_m3: f64,
    width_m: f64,
    velocity: Vec2,
    tangent: Vec2,
) -> ResistiveJacobian {
    let Flow {
        normal,
        vt,
        vn,
        at,
        an,
    } = Flow::new(velocity, tangent);
    let sum = an + at;
    let (c, dc) = coefficients.at_ratio_with_slope(an / sum);
    let k = -0.5 * water_density_kg_m3 * width_m;
    // f = k (P t + Q n) with P = C_t vt at, Q = C_n vn an; the coefficients depend on
    // u = an / (an + at), with du/dvt = -an (vt / at) / (an + at)^2 and
    // du/dvn = at (vn / an) / (an + at)^2.
    let s2 = sum * sum;
    let du_dvt = -an * (vt / at) / s2;
    let du_dvn = at * (vn / an) / s2;
    let p = c.tangential * vt * at;
    let q = c.normal * vn * an;
    let dp_dvt = dc.tangential * du_dvt * vt * at + c.tangential * (at + vt * vt / at);
    let dp_dvn = dc.tangential * du_dvn * vt * at;
    let dq_dvt = dc.normal * du_dvt * vn * an;
    let dq_dvn = dc.normal * du_dvn * vn * an + c.normal * (an + vn * vn / an);
    // d(vt, vn)/dv = (t, n).
    let grad_p = dp_dvt * tangent + dp_dvn * normal;
    let grad_q = dq_dvt * tangent + dq_dvn * normal;
    let d_velocity = k * (tangent * grad_p.transpose() + normal * grad_q.transpose());
    // A turn dt = tau n, dn = -tau t changes vt by tau vn and vn by -tau vt.
    let dp_dtau = dp_dvt * vn - dp_dvn * vt;
    let dq_dtau = dq_dvt * vn - dq_dvn * vt;
    let d_turn = k * ((dp_dtau - q) * tangent + (dq_dtau + p) * normal);
    ResistiveJacobian {
        force: k * (p * tangent + q * normal),
        d_velocity,
        d_turn,
    }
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

    #[test]
    fn jacobian_matches_central_differences() {
        let c = FinCoefficients::new(&HydroParams::default());
        let turn = |t: Vec2, a: f64| crate::math::rotation(a) * t;
        for (v, t) in [
            (Vec2::new(0.01, 0.0), Vec2::new(1.0, 0.0)),
            (Vec2::new(0.013, -0.021), Vec2::new(0.8, 0.6)),
            (Vec2::new(-0.002, 0.04), Vec2::new(-0.6, 0.8)),
            // Near the smoothing speed and near the angle hold.
            (Vec2::new(2e-4, 1e-4), Vec2::new(1.0, 0.0)),
            (Vec2::new(0.01, 0.0125), Vec2::new(1.0, 0.0)),
        ] {
            let j = resistive_force_jacobian(&c, 1000.0, 0.011, v, t);
            let f = resistive_force(&c, 1000.0, 0.011, v, t);
            assert!(
                (j.force - f).norm() <= 1e-15 * f.norm().max(1e-30),
                "{} vs {f}",
                j.force
            );
            let scale = j.d_velocity.norm();
            for axis in 0..2 {
                let h = 1e-4 * v.norm();
                let mut dv = Vec2::zeros();
                dv[axis] = h;
                let fd = (resistive_force(&c, 1000.0, 0.011, v + dv, t)
                    - resistive_force(&c, 1000.0, 0.011, v - dv, t))
                    / (2.0 * h);
                let an = j.d_velocity.column(axis).into_owned();
                assert!(
                    (fd - an).norm() < 1e-6 * scale,
                    "v {v} axis {axis}: {fd} vs {an}"
                );
            }
            let h = 1e-5;
            let fd = (resistive_force(&c, 1000.0, 0.011, v, turn(t, h))
                - resistive_force(&c, 1000.0, 0.011, v, turn(t, -h)))
                / (2.0 * h);
            assert!(
                (fd - j.d_turn).norm() < 1e-6 * j.d_turn.norm().max(f.norm()),
                "v {v}: {fd} vs {}",
                j.d_turn
            );
        }
    }
}
