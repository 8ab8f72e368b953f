//! Minimal realization by Kalman decomposition (eq 8.5 asks for "no uncontrollable and
//! unobservable states").
//!
//! The controllable subspace `span{B, AB, A^2 B, ...}` is built as an orthonormal Krylov
//! basis (block Arnoldi with re-orthogonalization, which stays accurate where the plain
//! controllability matrix `[B AB ... A^{n-1}B]` would mix a pole at -1006 with poles at
//! -0.2 and lose the slow directions to round-off). The subspace is A-invariant and contains
//! the range of B, so projecting onto it keeps the transfer matrix exactly; the observable
//! part is the same construction on the dual system.

use super::state_space::{Mat, StateSpace};
use nalgebra::DVector;

/// Relative tolerance for the rank decisions of the Kalman decomposition.
pub const MINREAL_TOL: f64 = 1e-9;

/// An orthonormal basis (as columns) of `span{B, AB, A^2 B, ...}`.
pub fn controllable_basis(a: &Mat, b: &Mat, rel_tol: f64) -> Mat {
    krylov(a, b, rel_tol).0
}

/// The number of new directions each Krylov block `A^k B` adds; on the dual pair
/// `(A^T, C^T)` the number of nonempty blocks before the basis is complete is the
/// observability index of eq 8.7.
pub fn krylov_block_sizes(a: &Mat, b: &Mat, rel_tol: f64) -> Vec<usize> {
    krylov(a, b, rel_tol).1
}

fn krylov(a: &Mat, b: &Mat, rel_tol: f64) -> (Mat, Vec<usize>) {
    let n = a.nrows();
    let a_norm = a.norm().max(f64::MIN_POSITIVE);
    let b_norm = b.norm();
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut sizes = Vec::new();
    if n == 0 || b_norm == 0.0 {
        return (Mat::zeros(n, 0), sizes);
    }
    let mut candidates: Vec<DVector<f64>> =
        (0..b.ncols()).map(|j| b.column(j).into_owned()).collect();
    let mut threshold = rel_tol * b_norm;
    while !candidates.is_empty() && basis.len() < n {
        let mut added = Vec::new();
        for v in candidates {
            let mut w = v;
            // Two passes of Gram-Schmidt keep the basis orthonormal to working precision.
            for _ in 0..2 {
                for q in basis.iter().chain(added.iter()) {
                    let proj = q.dot(&w);
                    w -= q * proj;
                }
            }
            let norm = w.norm();
            if norm > threshold && basis.len() + added.len() < n {
                added.push(w / norm);
            }
        }
        candidates = added.iter().map(|q| a * q).collect();
        if !added.is_empty() {
            sizes.push(added.len());
        }
        basis.extend(added);
        threshold = rel_tol * a_norm;
    }
    let mut m = Mat::zeros(n, basis.len());
    for (k, q) in basis.iter().enumerate() {
        m.set_column(k, q);
    }
    (m, sizes)
}

impl StateSpace {
    /// The controllable part (the uncontrollable modes removed).
    pub fn controllable_part(&self, rel_tol: f64) -> StateSpace {
        let q = controllable_basis(&self.a, &self.b, rel_tol);
        if q.ncols() == self.order() {
            return self.clone();
        }
        let qt = q.transpose();
        StateSpace {
            a: &qt * &self.a * &q,
            b: &qt * &self.b,
            c: &self.c * &q,
            d: self.d.clone(),
        }
    }

    /// The observable part (the unobservable modes removed).
    pub fn observable_part(&self, rel_tol: f64) -> StateSpace {
        let q = controllable_basis(&self.a.transpose(), &self.c.transpose(), rel_tol);
        if q.ncols() == self.order() {
            return self.clone();
        }
        let qt = q.transpose();
        StateSpace {
            a: &qt * &self.a * &q,
            b: &qt * &self.b,
            c: &self.c * &q,
            d: self.d.clone(),
        }
    }

    /// A minimal realization: controllable, then observable part (Kalman decomposition).
    pub fn minimal(&self, rel_tol: f64) -> StateSpace {
        self.controllable_part(rel_tol).observable_part(rel_tol)
    }

    /// True when no state can be removed.
    pub fn is_minimal(&self, rel_tol: f64) -> bool {
        controllable_basis(&self.a, &self.b, rel_tol).ncols() == self.order()
            && controllable_basis(&self.a.transpose(), &self.c.transpose(), rel_tol).ncols()
                == self.order()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::poly::C64;
    use crate::lti::tf::Tf;
    use crate::lti::tf_matrix::TfMatrix;

    #[test]
    fn shared_poles_merge_in_a_column() {
        // Two entries of one column with the same denominator need one set of states.
        let den = [1.0, 3.0, 2.0];
        let g = TfMatrix::new(
            2,
            1,
            vec![
                Tf::from_descending(&[1.0], &den).unwrap(),
                Tf::from_descending(&[1.0, 5.0], &den).unwrap(),
            ],
        )
        .unwrap();
        let full = StateSpace::from_tf_matrix(&g, "G").unwrap();
        assert_eq!(full.order(), 4);
        let min = full.minimal(MINREAL_TOL);
        assert_eq!(min.order(), 2);
        assert!(min.is_minimal(MINREAL_TOL));
        for s in [C64::new(0.3, 0.7), C64::new(-0.5, 2.0)] {
            assert!((min.eval(s).unwrap() - full.eval(s).unwrap()).norm() < 1e-12);
        }
    }

    #[test]
    fn stiff_plant_keeps_slow_modes() {
        // Poles at -1006 and -0.2 (the G11 block behind the seed's eq 8.6) next to slow ones.
        let g = TfMatrix::new(
            1,
            2,
            vec![
                Tf::from_descending(&[2.176e-3], &[0.005, 5.03, 1.0]).unwrap(),
                Tf::from_descending(&[-0.00094248, 0.0], &[1.0, 0.5, 0.3948]).unwrap(),
            ],
        )
        .unwrap();
        let full = StateSpace::from_tf_matrix(&g, "G").unwrap();
        let min = full.minimal(MINREAL_TOL);
        assert_eq!(min.order(), 4);
    }
}
