//! The fin coefficients of eq 4.17-4.19 tabulated for the right-hand side.
//!
//! The smooth coefficient curves of [`super::FinCoefficients`] cost an `atan2` for the
//! angle of attack, two softplus holds (an `exp` and a `log1p` each) and a `sin_cos` per
//! fin point, about a third of the vehicle's right-hand side. They depend on one number
//! only, so they are tabulated once per model as piecewise cubic Hermite polynomials with
//! the exact values and slopes at the knots.
//!
//! The table's variable is not the angle itself but the ratio
//! `u = |v_perp| / (|v_perp| + |v_par|)` in `[0, 1]`, with `tan(theta) = u / (1 - u)`: it
//! needs a division instead of an `atan2`, and it is uniform enough in `theta`
//! (`du/dtheta = 1 / (sin + cos)^2`, between 1/2 and 1) for equal intervals. With
//! [`INTERVALS`] intervals the table differs from the curves by less than 2e-8 in either
//! coefficient (test below), against coefficients of order 0.01 to 2 and the CFD fits'
//! own scatter of several per cent.

use super::coefficients::ResistiveCoefficients;

/// Number of equal intervals of the ratio `u` in the table.
pub const INTERVALS: usize = 1024;

/// The angle of attack of the ratio `u`, rad, and `d theta / du`.
fn angle_of_ratio(u: f64) -> (f64, f64) {
    let theta = u.atan2(1.0 - u);
    let dtheta_du = 1.0 / (u * u + (1.0 - u) * (1.0 - u));
    (theta, dtheta_du)
}

/// Cubic coefficients `a + b t + c t^2 + d t^3` on one interval, `t` in `[0, 1]`.
#[derive(Debug, Clone, Copy, Default)]
struct Cubic {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
}

impl Cubic {
    /// The Hermite cubic through values `f0, f1` with slopes `m0, m1` (per unit of `t`).
    fn hermite(f0: f64, m0: f64, f1: f64, m1: f64) -> Self {
        Self {
            a: f0,
            b: m0,
            c: 3.0 * (f1 - f0) - 2.0 * m0 - m1,
            d: 2.0 * (f0 - f1) + m0 + m1,
        }
    }

    #[inline]
    fn value(&self, t: f64) -> f64 {
        self.a + t * (self.b + t * (self.c + t * self.d))
    }

    #[inline]
    fn slope(&self, t: f64) -> f64 {
        self.b + t * (2.0 * self.c + 3.0 * t * self.d)
    }
}

/// The tabulated coefficient curves as functions of the ratio `u`.
#[derive(Debug, Clone)]
pub struct CoefficientTable {
    /// Per interval: the tangential and the normal coefficient's cubic.
    cubics: Vec<[Cubic; 2]>,
}

impl CoefficientTable {
    /// Tabulates the curves `at_with_slope(theta)` (values and their derivatives with
    /// respect to the angle of attack, smooth holds included).
    pub fn new(
        at_with_slope: &dyn Fn(f64) -> (ResistiveCoefficients, ResistiveCoefficients),
    ) -> Self {
        let h = 1.0 / INTERVALS as f64;
        let knot = |k: usize| {
            let u = k as f64 * h;
            let (theta, dtheta_du) = angle_of_ratio(u);
            let (c, dc) = at_with_slope(theta);
            // Slopes per unit of the interval variable t = (u - u_k) / h.
            (c, dc.tangential * dtheta_du * h, dc.normal * dtheta_du * h)
        };
        let mut cubics = Vec::with_capacity(INTERVALS);
        let mut left = knot(0);
        for k in 1..=INTERVALS {
            let right = knot(k);
            cubics.push([
                Cubic::hermite(left.0.tangential, left.1, right.0.tangential, right.1),
                Cubic::hermite(left.0.normal, left.2, right.0.normal, right.2),
            ]);
            left = right;
        }
        Self { cubics }
    }

    /// The interval of `u` (clamped to `[0, 1]`) and the position `t` inside it.
    #[inline]
    fn locate(&self, u: f64) -> (usize, f64) {
        let x = u.clamp(0.0, 1.0) * INTERVALS as f64;
        // `x as usize` truncates toward zero; u = 1 belongs to the last interval.
        let k = (x as usize).min(INTERVALS - 1);
        (k, x - k as f64)
    }

    /// The coefficients at ratio `u`.
    #[inline]
    pub fn at(&self, u: f64) -> ResistiveCoefficients {
        let (k, t) = self.locate(u);
        let [ct, cn] = &self.cubics[k];
        ResistiveCoefficients {
            tangential: ct.value(t),
            normal: cn.value(t),
        }
    }

    /// The coefficients at ratio `u` and their derivatives `d/du`.
    #[inline]
    pub fn at_with_slope(&self, u: f64) -> (ResistiveCoefficients, ResistiveCoefficients) {
        let (k, t) = self.locate(u);
        let [ct, cn] = &self.cubics[k];
        let per_u = INTERVALS as f64;
        (
            ResistiveCoefficients {
                tangential: ct.value(t),
                normal: cn.value(t),
            },
            ResistiveCoefficients {
                tangential: ct.slope(t) * per_u,
                normal: cn.slope(t) * per_u,
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hydro::FinCoefficients;
    use crate::params::HydroParams;

    /// The table reproduces the smooth curves, values and slopes, between the knots too.
    #[test]
    fn table_matches_the_smooth_curves_between_knots() {
        let curves = FinCoefficients::new(&HydroParams::default());
        let table = CoefficientTable::new(&|theta| curves.at_with_slope(theta));
        let (mut err_value, mut err_slope) = (0.0f64, 0.0f64);
        // 7 points per interval, none on a knot.
        let n = 7 * INTERVALS;
        for i in 0..n {
            let u = (i as f64 + 0.5) / n as f64;
            let (theta, dtheta_du) = angle_of_ratio(u);
            let (c, dc) = curves.at_with_slope(theta);
            let (tc, tdc) = table.at_with_slope(u);
            assert_eq!(table.at(u), tc);
            err_value = err_value
                .max((tc.tangential - c.tangential).abs())
                .max((tc.normal - c.normal).abs());
            err_slope = err_slope
                .max((tdc.tangential - dc.tangential * dtheta_du).abs())
                .max((tdc.normal - dc.normal * dtheta_du).abs());
        }
        assert!(err_value < 2e-8, "largest value error {err_value:e}");
        // Slopes are of order 1 to 10 per unit u; the cubic's slope error is one order of
        // the interval less accurate than its value.
        assert!(err_slope < 5e-5, "largest slope error {err_slope:e}");
    }

    /// The ends: u = 0 is flow along the axis, u = 1 flow across it; beyond is clamped.
    #[test]
    fn ends_are_the_axial_and_the_normal_flow() {
        let curves = FinCoefficients::new(&HydroParams::default());
        let table = CoefficientTable::new(&|theta| curves.at_with_slope(theta));
        let axial = curves.at(0.0);
        let across = curves.at(std::f64::consts::FRAC_PI_2);
        assert!((table.at(0.0).tangential - axial.tangential).abs() < 1e-15);
        assert!((table.at(1.0).normal - across.normal).abs() < 1e-15);
        assert_eq!(table.at(1.5), table.at(1.0));
        assert_eq!(table.at(-0.5), table.at(0.0));
    }
}
