//! Hermite shape functions (eq 3.2, resolved) and the axial-shortening matrix `N_s` (eq 3.7).
//!
//! The seed's eq 3.2 prints `N1 = (2x^2 - 3x^2 L + L^3)/L^3`, `N3 = (-2x^3 + 3x^3 L)/L^3`
//! and the like; those are neither dimensionally consistent nor interpolating. The cubic
//! Hermite functions of an Euler-Bernoulli element, with `xi = x/L`, are
//! `N1 = 1 - 3 xi^2 + 2 xi^3`, `N2 = L (xi - 2 xi^2 + xi^3)`, `N3 = 3 xi^2 - 2 xi^3`,
//! `N4 = L (-xi^2 + xi^3)` (docs/model.md, "eq 3.2"). In the local frame the first node is
//! clamped (`v_i1 = phi_i1 = 0`), so only `N3` and `N4` carry the element's coordinates
//! `(v_i2, phi_i2)`.
//!
//! `N_s(x) = -1/2 int_0^x N'^T N' dx` restricted to `(v_i2, phi_i2)` is a 2x2 matrix of
//! quintic polynomials in `xi`, integrated here in closed form.

use crate::math::Mat2;

/// The shape functions of one element of length `length_m`, restricted to node 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HermiteElement {
    /// Element length `L_i`, m.
    pub length_m: f64,
}

impl HermiteElement {
    /// `(N3, N4)` at `x` (m from node 1).
    #[inline]
    pub fn n(&self, x: f64) -> (f64, f64) {
        let l = self.length_m;
        let xi = x / l;
        (
            3.0 * xi * xi - 2.0 * xi * xi * xi,
            l * (-xi * xi + xi * xi * xi),
        )
    }

    /// `(N3', N4')`, derivatives with respect to `x`.
    #[inline]
    pub fn dn(&self, x: f64) -> (f64, f64) {
        let l = self.length_m;
        let xi = x / l;
        ((6.0 * xi - 6.0 * xi * xi) / l, -2.0 * xi + 3.0 * xi * xi)
    }

    /// `(N3'', N4'')`, second derivatives with respect to `x`.
    #[inline]
    pub fn ddn(&self, x: f64) -> (f64, f64) {
        let l = self.length_m;
        let xi = x / l;
        ((6.0 - 12.0 * xi) / (l * l), (-2.0 + 6.0 * xi) / l)
    }

    /// The full four shape functions `(N1, N2, N3, N4)` of eq 3.2 (resolved), for tests
    /// and for users who need the node-1 terms.
    pub fn full(&self, x: f64) -> [f64; 4] {
        let l = self.length_m;
        let xi = x / l;
        let (n3, n4) = self.n(x);
        [
            1.0 - 3.0 * xi * xi + 2.0 * xi * xi * xi,
            l * (xi - 2.0 * xi * xi + xi * xi * xi),
            n3,
            n4,
        ]
    }
}

/// `N_s(x)` of eq 3.7 for the node-2 coordinates: `u(x) = q^T N_s(x) q` with `q = (v, phi)`.
pub fn axial_matrix(element: &HermiteElement, x: f64) -> Mat2 {
    let l = element.length_m;
    let xi = x / l;
    let (x2, x3, x4, x5) = (xi * xi, xi * xi * xi, xi.powi(4), xi.powi(5));
    let s11 = 36.0 * (x3 / 3.0 - x4 / 2.0 + x5 / 5.0) / l;
    let s12 = 6.0 * (-2.0 * x3 / 3.0 + 5.0 * x4 / 4.0 - 3.0 * x5 / 5.0);
    let s22 = l * (4.0 * x3 / 3.0 - 3.0 * x4 + 9.0 * x5 / 5.0);
    let _ = x2;
    -0.5 * Mat2::new(s11, s12, s12, s22)
}

/// `dN_s/dx = -1/2 N'^T N'`, for the slope of the deformed axis: `u'(x) = q^T N_s'(x) q`.
pub fn axial_matrix_rate(element: &HermiteElement, x: f64) -> Mat2 {
    let (a, b) = element.dn(x);
    -0.5 * Mat2::new(a * a, a * b, a * b, b * b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_functions_interpolate_nodes() {
        let e = HermiteElement { length_m: 0.0215 };
        let l = e.length_m;
        let at0 = e.full(0.0);
        let at1 = e.full(l);
        assert_eq!(at0, [1.0, 0.0, 0.0, 0.0]);
        assert!((at1[2] - 1.0).abs() < 1e-15 && at1[0].abs() < 1e-15);
        assert!(at1[1].abs() < 1e-15 && at1[3].abs() < 1e-15);
        // Slopes: N3'(L) = 0, N4'(L) = 1, N3'(0) = N4'(0) = 0.
        let (a, b) = e.dn(l);
        assert!(a.abs() < 1e-12 && (b - 1.0).abs() < 1e-12);
        let (a, b) = e.dn(0.0);
        assert!(a.abs() < 1e-15 && b.abs() < 1e-15);
        // Partition of unity of the translational functions.
        for k in 0..=10 {
            let x = l * k as f64 / 10.0;
            let f = e.full(x);
            assert!((f[0] + f[2] - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn axial_matrix_matches_numerical_integral_and_geometric_stiffness() {
        let e = HermiteElement { length_m: 0.03 };
        let l = e.length_m;
        // At x = L: the classic geometric-stiffness entries -3/(5L), 1/20, -L/15.
        let s = axial_matrix(&e, l);
        assert!((s[(0, 0)] + 3.0 / (5.0 * l)).abs() < 1e-12);
        assert!((s[(0, 1)] - 1.0 / 20.0).abs() < 1e-12);
        assert!((s[(1, 1)] + l / 15.0).abs() < 1e-12);
        // Against a fine trapezoid integral of -1/2 N'^T N' at an interior point.
        let x = 0.37 * l;
        let steps = 20_000;
        let mut acc = Mat2::zeros();
        for k in 0..steps {
            let a = x * k as f64 / steps as f64;
            let b = x * (k + 1) as f64 / steps as f64;
            acc += 0.5 * (b - a) * (axial_matrix_rate(&e, a) + axial_matrix_rate(&e, b));
        }
        // The trapezoid rule's error is h^2 f'' x / 12, about 3e-8 here.
        let exact = axial_matrix(&e, x);
        assert!(
            (acc - exact).norm() < 1e-7 * exact.norm(),
            "{acc} vs {exact}"
        );
    }
}
