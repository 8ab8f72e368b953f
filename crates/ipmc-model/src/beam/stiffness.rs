//! Element stiffness `K_i = EI int N''^T N'' dx` (eq 3.15), restricted to node 2.

use crate::math::Mat2;

/// The 2x2 stiffness of an element of length `length_m` for `(v_i2, phi_i2)`:
/// `EI / L^3 [[12, -6L], [-6L, 4 L^2]]`.
pub fn element_stiffness(ei_nm2: f64, length_m: f64) -> Mat2 {
    let l = length_m;
    let k = ei_nm2 / (l * l * l);
    Mat2::new(12.0 * k, -6.0 * l * k, -6.0 * l * k, 4.0 * l * l * k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam::HermiteElement;
    use crate::math::gauss_legendre_unit;

    #[test]
    fn closed_form_matches_quadrature_of_eq_3_15() {
        let ei = 2.27e-6;
        let l = 0.0215;
        let e = HermiteElement { length_m: l };
        let (x, w) = gauss_legendre_unit(3);
        let mut k = Mat2::zeros();
        for (xi, wi) in x.iter().zip(&w) {
            let (a, b) = e.ddn(xi * l);
            k += ei * wi * l * Mat2::new(a * a, a * b, a * b, b * b);
        }
        assert!((k - element_stiffness(ei, l)).norm() < 1e-9 * k.norm());
    }

    #[test]
    fn pure_moment_gives_constant_curvature() {
        // K [v, phi] = [0, u] -> v = u L^2 / (2 EI), phi = u L / EI (circular arc, small).
        let (ei, l, u) = (2.27e-6, 0.043, 1e-6);
        let q = element_stiffness(ei, l).try_inverse().unwrap() * nalgebra::Vector2::new(0.0, u);
        assert!((q.x - u * l * l / (2.0 * ei)).abs() < 1e-12);
        assert!((q.y - u * l / ei).abs() < 1e-12);
    }
}
