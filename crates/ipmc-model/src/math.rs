//! Fixed-size and dynamic linear-algebra aliases used across ipmc.
//!
//! Planar kinematics (eq 3.9, 4.1) lives in 2-vectors and 2x2 rotations; the generalized
//! coordinates of a vehicle with n elements (2n + 3 of them, eq 4.9) live in dynamic vectors
//! because n is chosen in the scenario.

/// A point or vector in the plane, metres or metres per second.
pub type Vec2 = nalgebra::Vector2<f64>;
/// A 2x2 matrix (rotation `T_Phi` of eq 3.10, or a 2x2 block).
pub type Mat2 = nalgebra::Matrix2<f64>;
/// A dynamically sized column vector.
pub type DVec = nalgebra::DVector<f64>;
/// A dynamically sized matrix.
pub type DMat = nalgebra::DMatrix<f64>;

/// The rotation `T_Phi` of eq 3.10.
#[inline]
pub fn rotation(angle_rad: f64) -> Mat2 {
    let (s, c) = angle_rad.sin_cos();
    Mat2::new(c, -s, s, c)
}

/// Rotates a plane vector by +90 degrees: `J v` with `J = [[0, -1], [1, 0]]`, so that
/// `d/dtheta (T(theta) v) = J T(theta) v`.
#[inline]
pub fn perp(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// 1-D Gauss-Legendre nodes and weights on [0, 1] for the quadratures of eq 3.13 and 4.13.
pub fn gauss_legendre_unit(points: usize) -> (Vec<f64>, Vec<f64>) {
    // Nodes and weights on [-1, 1], mapped to [0, 1] below.
    let (x, w): (&[f64], &[f64]) = match points {
        1 => (&[0.0], &[2.0]),
        2 => (
            &[-0.577_350_269_189_625_8, 0.577_350_269_189_625_8],
            &[1.0, 1.0],
        ),
        3 => (
            &[-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4],
            &[
                0.555_555_555_555_555_6,
                0.888_888_888_888_888_9,
                0.555_555_555_555_555_6,
            ],
        ),
        4 => (
            &[
                -0.861_136_311_594_052_6,
                -0.339_981_043_584_856_3,
                0.339_981_043_584_856_3,
                0.861_136_311_594_052_6,
            ],
            &[
                0.347_854_845_137_453_9,
                0.652_145_154_862_546_1,
                0.652_145_154_862_546_1,
                0.347_854_845_137_453_9,
            ],
        ),
        5 => (
            &[
                -0.906_179_845_938_664,
                -0.538_469_310_105_683,
                0.0,
                0.538_469_310_105_683,
                0.906_179_845_938_664,
            ],
            &[
                0.236_926_885_056_189_1,
                0.478_628_670_499_366_5,
                0.568_888_888_888_888_9,
                0.478_628_670_499_366_5,
                0.236_926_885_056_189_1,
            ],
        ),
        _ => (
            &[
                -0.932_469_514_203_152,
                -0.661_209_386_466_264_5,
                -0.238_619_186_083_196_9,
                0.238_619_186_083_196_9,
                0.661_209_386_466_264_5,
                0.932_469_514_203_152,
            ],
            &[
                0.171_324_492_379_170_3,
                0.360_761_573_048_138_6,
                0.467_913_934_572_691,
                0.467_913_934_572_691,
                0.360_761_573_048_138_6,
                0.171_324_492_379_170_3,
            ],
        ),
    };
    (
        x.iter().map(|xi| 0.5 * (xi + 1.0)).collect(),
        w.iter().map(|wi| 0.5 * wi).collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_rules_integrate_polynomials_exactly() {
        for p in 1..=6 {
            let (x, w) = gauss_legendre_unit(p);
            // A p-point rule integrates degree 2p - 1 exactly: int_0^1 s^k ds = 1/(k+1).
            for k in 0..(2 * p) {
                let q: f64 = x
                    .iter()
                    .zip(&w)
                    .map(|(xi, wi)| wi * xi.powi(k as i32))
                    .sum();
                assert!(
                    (q - 1.0 / (k as f64 + 1.0)).abs() < 1e-14,
                    "p={p} k={k} q={q}"
                );
            }
        }
    }

    #[test]
    fn perp_is_derivative_of_rotation() {
        let v = Vec2::new(0.3, -1.2);
        let a = 0.7;
        let h = 1e-7;
        let d = (rotation(a + h) * v - rotation(a - h) * v) / (2.0 * h);
        assert!((d - perp(rotation(a) * v)).norm() < 1e-8);
    }
}
