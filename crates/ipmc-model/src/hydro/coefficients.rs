//! Fin force coefficients: the CFD fits `C_D(theta)`, `C_L(theta)` (eq 4.17-4.18) and their
//! mapping to the element's tangential and normal coefficients (eq 4.19).
//!
//! The CFD gives drag along the flow and lift across it for a plate at angle of attack
//! `theta`. Projected on the plate's own axes these are the flat-plate relations
//! `C_n = C_D sin(theta) + C_L cos(theta)` and `C_t = C_D cos(theta) - C_L sin(theta)`.
//! The seed's eq 4.19 prints the rotation with the signs of the opposite sense
//! (`C_t = C_D cos + C_L sin`, `C_n = -C_D sin + C_L cos`), which makes the normal
//! coefficient negative above 0.80 rad and the fin produce no thrust (docs/model.md,
//! "eq 4.19"). A resistive force model cannot represent the leading-edge suction that makes
//! the projected `C_t` slightly negative between about 0.35 and 0.85 rad, so `C_t` is held
//! at zero or above. Beyond the fits' range (`theta > 0.9 rad`) both coefficients are held
//! at their value at the end of the range: a plate past stall.
//!
//! Both holds are made smooth (a softplus of width [`SMOOTH_ANGLE_RAD`] for the angle and
//! [`SMOOTH_COEFF`] for `C_t`), because a kink in a force repeated at every stroke of the
//! fin forces an error-controlled integrator into tiny steps; the smoothing changes the
//! coefficients by less than 1 % of their range.

use std::sync::Arc;

use super::CoefficientTable;
use crate::params::{poly_eval, HydroParams};

/// Width of the smooth hold of the angle of attack at the fits' end, rad.
pub const SMOOTH_ANGLE_RAD: f64 = 0.02;
/// Width of the smooth floor of `C_t` at zero.
pub const SMOOTH_COEFF: f64 = 0.005;

/// Tangential and normal coefficients at one angle of attack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResistiveCoefficients {
    /// `C_t` of eq 4.10.
    pub tangential: f64,
    /// `C_n` of eq 4.11.
    pub normal: f64,
}

/// `w ln(1 + e^{x/w})`, a smooth `max(x, 0)`, evaluated without overflow.
#[inline]
fn softplus(x: f64, w: f64) -> f64 {
    let z = x / w;
    if z > 30.0 {
        x
    } else if z < -30.0 {
        w * z.exp()
    } else {
        w * z.exp().ln_1p()
    }
}

/// Derivative of [`softplus`] with respect to `x`: the logistic function of `x / w`,
/// with the same branches (so that it is the exact derivative of what is evaluated).
#[inline]
fn softplus_slope(x: f64, w: f64) -> f64 {
    let z = x / w;
    if z > 30.0 {
        1.0
    } else if z < -30.0 {
        z.exp()
    } else {
        1.0 / (1.0 + (-z).exp())
    }
}

/// A polynomial with ascending coefficients and its derivative at `x` (Horner).
#[inline]
fn poly_with_slope(ascending: &[f64], x: f64) -> (f64, f64) {
    let mut p = 0.0;
    let mut dp = 0.0;
    for c in ascending.iter().rev() {
        dp = dp * x + p;
        p = p * x + c;
    }
    (p, dp)
}

/// The smooth coefficient curves: the fits of eq 4.17-4.18, projected by eq 4.19, with the
/// two smooth holds.
#[derive(Debug, Clone)]
struct SmoothCurves {
    cd: Vec<f64>,
    cl: Vec<f64>,
    angle_max_rad: f64,
}

impl SmoothCurves {
    #[inline]
    fn at(&self, theta_rad: f64) -> ResistiveCoefficients {
        let th = self.angle_max_rad - softplus(self.angle_max_rad - theta_rad, SMOOTH_ANGLE_RAD);
        let cd = poly_eval(&self.cd, th);
        let cl = poly_eval(&self.cl, th);
        let (s, c) = th.sin_cos();
        ResistiveCoefficients {
            tangential: softplus(cd * c - cl * s, SMOOTH_COEFF),
            normal: cd * s + cl * c,
        }
    }

    fn at_with_slope(&self, theta_rad: f64) -> (ResistiveCoefficients, ResistiveCoefficients) {
        let hold = self.angle_max_rad - theta_rad;
        let th = self.angle_max_rad - softplus(hold, SMOOTH_ANGLE_RAD);
        let dth = softplus_slope(hold, SMOOTH_ANGLE_RAD);
        let (cd, dcd) = poly_with_slope(&self.cd, th);
        let (cl, dcl) = poly_with_slope(&self.cl, th);
        let (s, c) = th.sin_cos();
        let raw_t = cd * c - cl * s;
        let draw_t = dcd * c - cd * s - dcl * s - cl * c;
        let normal = cd * s + cl * c;
        let dnormal = dcd * s + cd * c + dcl * c - cl * s;
        (
            ResistiveCoefficients {
                tangential: softplus(raw_t, SMOOTH_COEFF),
                normal,
            },
            ResistiveCoefficients {
                tangential: softplus_slope(raw_t, SMOOTH_COEFF) * draw_t * dth,
                normal: dnormal * dth,
            },
        )
    }
}

/// The coefficient curves of a fin, with their table for the right-hand side.
#[derive(Debug, Clone)]
pub struct FinCoefficients {
    curves: SmoothCurves,
    table: Arc<CoefficientTable>,
}

impl FinCoefficients {
    /// Builds the curves from `params` and tabulates them.
    pub fn new(params: &HydroParams) -> Self {
        let curves = SmoothCurves {
            cd: params.cd_poly.clone(),
            cl: params.cl_poly.clone(),
            angle_max_rad: params.angle_max_rad.min(std::f64::consts::FRAC_PI_2),
        };
        let table = Arc::new(CoefficientTable::new(&|theta| curves.at_with_slope(theta)));
        Self { curves, table }
    }

    /// The coefficients at the flow ratio `u = |v_perp| / (|v_perp| + |v_par|)` (the angle
    /// of attack `theta = atan(u / (1 - u))`), from the table.
    #[inline]
    pub fn at_ratio(&self, u: f64) -> ResistiveCoefficients {
        self.table.at(u)
    }

    /// [`FinCoefficients::at_ratio`] and its derivatives `d/du`, from the table.
    #[inline]
    pub fn at_ratio_with_slope(&self, u: f64) -> (ResistiveCoefficients, ResistiveCoefficients) {
        self.table.at_with_slope(u)
    }

    /// Eq 4.17-4.19 (resolved) with sharp holds, for reference and tests.
    pub fn exact(params: &HydroParams, theta_rad: f64) -> ResistiveCoefficients {
        let amax = params.angle_max_rad.min(std::f64::consts::FRAC_PI_2);
        let th = theta_rad.clamp(0.0, amax);
        let cd = poly_eval(&params.cd_poly, th);
        let cl = poly_eval(&params.cl_poly, th);
        let (s, c) = th.sin_cos();
        ResistiveCoefficients {
            tangential: (cd * c - cl * s).max(0.0),
            normal: cd * s + cl * c,
        }
    }

    /// The coefficients at angle of attack `theta_rad` in [0, pi/2], with smooth holds.
    #[inline]
    pub fn at(&self, theta_rad: f64) -> ResistiveCoefficients {
        self.curves.at(theta_rad)
    }

    /// The coefficients at `theta_rad` (exactly those of [`FinCoefficients::at`]) and
    /// their derivatives with respect to the angle, for the analytic Jacobian of the
    /// resistive forces.
    pub fn at_with_slope(&self, theta_rad: f64) -> (ResistiveCoefficients, ResistiveCoefficients) {
        self.curves.at_with_slope(theta_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slopes_are_the_derivatives_of_the_smooth_curves() {
        let t = FinCoefficients::new(&HydroParams::default());
        // Across the whole range, including both smooth holds (near 0.9 rad and where the
        // projected C_t crosses zero): central differences agree to 1e-6.
        for k in 1..157 {
            let th = k as f64 * 0.01;
            let (c, d) = t.at_with_slope(th);
            assert_eq!(c, t.at(th));
            let h = 1e-6;
            let (p, m) = (t.at(th + h), t.at(th - h));
            let dt = (p.tangential - m.tangential) / (2.0 * h);
            let dn = (p.normal - m.normal) / (2.0 * h);
            assert!(
                (d.tangential - dt).abs() < 1e-6,
                "{th}: {} vs {dt}",
                d.tangential
            );
            assert!((d.normal - dn).abs() < 1e-6, "{th}: {} vs {dn}", d.normal);
        }
    }

    #[test]
    fn normal_coefficient_is_positive_and_flat_plate_like() {
        let p = HydroParams::default();
        // C_L(0.9) with the printed cubic sign would be -7.9; resolved it is about 1.0.
        let cl = poly_eval(&p.cl_poly, 0.9);
        assert!((cl - 1.016).abs() < 0.01, "{cl}");
        for k in 0..=90 {
            let th = k as f64 * 0.01;
            let c = FinCoefficients::exact(&p, th);
            assert!(c.normal >= 0.0, "C_n({th}) = {}", c.normal);
            assert!(c.tangential >= 0.0);
        }
        // At 0.9 rad the normal coefficient is that of a flat plate past stall (about 1.66),
        // at zero incidence the tangential one is the skin friction C_D(0) = 0.1793.
        let c = FinCoefficients::exact(&p, 0.9);
        assert!((c.normal - 1.665).abs() < 0.01, "{}", c.normal);
        let c0 = FinCoefficients::exact(&p, 0.0);
        assert!((c0.tangential - 0.1793).abs() < 1e-12);
        assert!((c0.normal - 0.0035).abs() < 1e-12);
    }

    /// Docs/model.md, eq 4.18: the resolved `C_L` peaks at 1.377 at 0.49 rad.
    #[test]
    fn resolved_lift_peaks_at_1_377_near_0_49_rad() {
        let p = HydroParams::default();
        let (cl, th) = (0..=9000)
            .map(|k| (poly_eval(&p.cl_poly, k as f64 * 1e-4), k as f64 * 1e-4))
            .fold(
                (f64::NEG_INFINITY, 0.0),
                |a, b| if b.0 > a.0 { b } else { a },
            );
        assert!((cl - 1.377).abs() < 5e-4, "{cl}");
        assert!((th - 0.49).abs() < 0.005, "{th}");
    }

    /// Docs/model.md, eq 4.19: the printed rotation `C_n = -C_D sin + C_L cos` turns
    /// negative at 0.45 rad with eq 4.18 as printed (its linear term read as `6.7958
    /// theta`), at 0.64 rad with that term read literally as a constant, and at 0.80 rad
    /// with the resolved `C_L`; the resolved rotation stays positive (test above).
    #[test]
    fn printed_eq_4_19_turns_the_normal_coefficient_negative() {
        let p = HydroParams::default();
        let printed_cl = [0.0035, 6.7958, -10.8746, -6.1386, -1.1744];
        let literal_cl = [0.0035 + 6.7958, 0.0, -10.8746, -6.1386, -1.1744];
        for (cl_poly, at_rad) in [
            (&printed_cl[..], 0.45),
            (&literal_cl[..], 0.64),
            (&p.cl_poly[..], 0.80),
        ] {
            let printed_cn =
                |th: f64| -poly_eval(&p.cd_poly, th) * th.sin() + poly_eval(cl_poly, th) * th.cos();
            let first = (1..=9000)
                .map(|k| k as f64 * 1e-4)
                .find(|&th| printed_cn(th) < 0.0)
                .unwrap();
            assert!((first - at_rad).abs() < 0.005, "{cl_poly:?}: {first}");
        }
    }

    #[test]
    fn smooth_curves_stay_within_one_percent_of_the_sharp_ones() {
        let p = HydroParams::default();
        let t = FinCoefficients::new(&p);
        let range = 1.7;
        for k in 0..=157 {
            let th = k as f64 * 0.01;
            let a = t.at(th);
            let e = FinCoefficients::exact(&p, th);
            assert!(
                (a.normal - e.normal).abs() < 0.01 * range,
                "{th}: {} vs {}",
                a.normal,
                e.normal
            );
            assert!((a.tangential - e.tangential).abs() < 0.01 * range, "{th}");
        }
    }
}
