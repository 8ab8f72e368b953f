//! The discrete algebraic Riccati equation, solved by the structure-preserving doubling
//! algorithm; it gives the observer gain of the anti-windup scheme of the decoupling
//! controller (a stabilizing gain that exists whenever the pair is detectable).
//!
//! `X = A^T X A - A^T X B (R + B^T X B)^{-1} B^T X A + Q` with the iteration
//! `A_{k+1} = A_k (I + G_k H_k)^{-1} A_k`,
//! `G_{k+1} = G_k + A_k (I + G_k H_k)^{-1} G_k A_k^T`,
//! `H_{k+1} = H_k + A_k^T H_k (I + G_k H_k)^{-1} A_k`,
//! from `A_0 = A, G_0 = B R^{-1} B^T, H_0 = Q`; `H_k` converges quadratically to `X`.

use super::state_space::Mat;
use crate::error::ControlError;

/// Solves the DARE for the stabilizing solution `X`.
pub fn dare(a: &Mat, b: &Mat, q: &Mat, r: &Mat) -> Result<Mat, ControlError> {
    let n = a.nrows();
    let r_inv = r
        .clone()
        .try_inverse()
        .ok_or_else(|| ControlError::Singular {
            name: "R (Riccati input weight)".into(),
            reason: "must be positive definite".into(),
        })?;
    let mut ak = a.clone();
    let mut gk = b * r_inv * b.transpose();
    let mut hk = q.clone();
    let id = Mat::identity(n, n);
    let max_iter = 100;
    for it in 0..max_iter {
        let w = (&id + &gk * &hk)
            .try_inverse()
            .ok_or_else(|| ControlError::Singular {
                name: "I + G H (Riccati doubling)".into(),
                reason: "the pair is not stabilizable/detectable".into(),
            })?;
        let a_next = &ak * &w * &ak;
        let g_next = &gk + &ak * &w * &gk * ak.transpose();
        let h_next = &hk + ak.transpose() * &hk * &w * &ak;
        let change = (&h_next - &hk).norm() / h_next.norm().max(1e-300);
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if hk.iter().any(|x| !x.is_finite()) {
            return Err(ControlError::NoConvergence {
                what: "Riccati doubling".into(),
                iterations: it + 1,
                residual: f64::INFINITY,
            });
        }
        if change < 1e-13 {
            let x = (&hk + hk.transpose()) * 0.5;
            return Ok(x);
        }
    }
    Err(ControlError::NoConvergence {
        what: "Riccati doubling".into(),
        iterations: max_iter,
        residual: f64::NAN,
    })
}

/// Spectral radius (largest eigenvalue magnitude).
pub fn spectral_radius(a: &Mat) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    a.complex_eigenvalues()
        .iter()
        .fold(0.0_f64, |m, z| m.max(z.norm()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_riccati_has_closed_form() {
        // x = a^2 x - a^2 x^2 b^2/(r + b^2 x) + q, with a = 1.2, b = 1, q = 1, r = 1.
        let x = dare(
            &Mat::from_element(1, 1, 1.2),
            &Mat::from_element(1, 1, 1.0),
            &Mat::from_element(1, 1, 1.0),
            &Mat::from_element(1, 1, 1.0),
        )
        .unwrap()[(0, 0)];
        let res = 1.44 * x - 1.44 * x * x / (1.0 + x) + 1.0 - x;
        assert!(res.abs() < 1e-10, "residual {res}");
        // The closed loop a - b k with k = a b x/(r + b^2 x) is stable.
        let k = 1.2 * x / (1.0 + x);
        assert!((1.2 - k).abs() < 1.0);
    }

    #[test]
    fn doubling_stabilizes_an_integrator_pair() {
        // Two integrators (the decoupler's poles at s = 0, after Tustin) with one input.
        let a = Mat::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 1.0]);
        let b = Mat::from_row_slice(2, 1, &[0.005, 0.1]);
        let x = dare(&a, &b, &Mat::identity(2, 2), &Mat::identity(1, 1)).unwrap();
        let k = (Mat::identity(1, 1) + b.transpose() * &x * &b)
            .try_inverse()
            .unwrap()
            * b.transpose()
            * &x
            * &a;
        assert!(spectral_radius(&(&a - &b * k)) < 1.0);
    }
}
