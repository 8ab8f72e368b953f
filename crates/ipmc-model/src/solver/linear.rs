//! The linear systems of a Rosenbrock step, `(c I - W) x = r` with `c = 1 / (h gamma)`,
//! dense or by block elimination for second-order systems.
//!
//! A mechanical model written as a first-order system, `y = [q, q', w]` with
//! `f = [q', a(q, q', w), g(t, w)]`, has a Jacobian with the blocks
//!
//! ```text
//!        q     q'    w
//! q   [  0     I     0   ]
//! q'  [  Aq    Av    Aw  ]
//! w   [  0     0     Gw  ]
//! ```
//!
//! (the fin: `q` the 2n + 3 coordinates of eq 4.9, `w` the 2n electrical states of eq 2.11,
//! which do not depend on the mechanics). Eliminating `x_q = (r_q + x_q') / c` leaves
//!
//! - `(c I - Gw) x_w = r_w`,
//! - `(c^2 I - c Av - Aq) x_q' = c r_q' + c Aw x_w + Aq r_q`,
//!
//! so only an `N x N` and an `m x m` matrix are factorized instead of the
//! `(2N + m) x (2N + m)` one: at n = 2 elements 7 and 4 unknowns instead of 18
//! (factorization 14x cheaper), at n = 4 11 and 8 instead of 30 (19x). The result is the
//! same solution of the same linear system, only the rounding differs.

use super::lu::{DenseLu, LuFailure};
use super::JacobianStructure;
use crate::math::DMat;

/// The factorized matrix `c I - W` of the current step.
#[derive(Debug, Clone)]
pub(crate) enum StepMatrix {
    /// One LU of the whole matrix.
    Dense(DenseLu),
    /// Block elimination of a second-order system (see the module documentation).
    SecondOrder(Box<SecondOrderLu>),
}

/// Factors and work space of the block elimination.
#[derive(Debug, Clone)]
pub(crate) struct SecondOrderLu {
    /// Number of positions `N`.
    n: usize,
    /// Number of other states `m`.
    m: usize,
    /// `c = 1 / (h gamma)` of the current factorization.
    c: f64,
    /// LU of `c^2 I - c Av - Aq`.
    s: DenseLu,
    /// LU of `c I - Gw` (empty when `m = 0`).
    e: DenseLu,
    /// `Aq`, row-major `N x N`.
    aq: Vec<f64>,
    /// `Aw`, row-major `N x m`.
    aw: Vec<f64>,
    /// A right-hand side of length `N`.
    work: Vec<f64>,
}

impl StepMatrix {
    /// Work space for a system of dimension `dim` with the given structure.
    pub(crate) fn new(dim: usize, structure: JacobianStructure) -> Self {
        match structure {
            JacobianStructure::SecondOrder { positions }
                if 2 * positions <= dim && positions > 0 =>
            {
                let n = positions;
                let m = dim - 2 * n;
                StepMatrix::SecondOrder(Box::new(SecondOrderLu {
                    n,
                    m,
                    c: 0.0,
                    s: DenseLu::new(n),
                    e: DenseLu::new(m),
                    aq: vec![0.0; n * n],
                    aw: vec![0.0; n * m],
                    work: vec![0.0; n],
                }))
            }
            _ => StepMatrix::Dense(DenseLu::new(dim)),
        }
    }

    /// Factorizes `c I - jac`. For a second-order structure only the blocks `Aq`, `Av`,
    /// `Aw` and `Gw` of `jac` are read; the others are taken as exact (`0`, `I`, `0`, `0`,
    /// `0`).
    pub(crate) fn factor(&mut self, jac: &DMat, c: f64) -> Result<(), LuFailure> {
        match self {
            StepMatrix::Dense(lu) => {
                let dim = jac.nrows();
                for i in 0..dim {
                    for j in 0..dim {
                        let d = if i == j { c } else { 0.0 };
                        lu.set(i, j, d - jac[(i, j)]);
                    }
                }
                lu.factor()
            }
            StepMatrix::SecondOrder(b) => {
                let (n, m) = (b.n, b.m);
                b.c = c;
                for i in 0..n {
                    for j in 0..n {
                        let aq = jac[(n + i, j)];
                        let av = jac[(n + i, n + j)];
                        b.aq[i * n + j] = aq;
                        let d = if i == j { c * c } else { 0.0 };
                        b.s.set(i, j, d - c * av - aq);
                    }
                    for j in 0..m {
                        b.aw[i * m + j] = jac[(n + i, 2 * n + j)];
                    }
                }
                for i in 0..m {
                    for j in 0..m {
                        let d = if i == j { c } else { 0.0 };
                        b.e.set(i, j, d - jac[(2 * n + i, 2 * n + j)]);
                    }
                }
                b.s.factor()?;
                if m > 0 {
                    b.e.factor()?;
                }
                Ok(())
            }
        }
    }

    /// Solves `(c I - W) x = r` in place with the last successful factorization.
    pub(crate) fn solve_in_place(&mut self, r: &mut [f64]) {
        match self {
            StepMatrix::Dense(lu) => lu.solve_in_place(r),
            StepMatrix::SecondOrder(b) => {
                let (n, m, c) = (b.n, b.m, b.c);
                let (rq, rest) = r.split_at_mut(n);
                let (rv, rw) = rest.split_at_mut(n);
                if m > 0 {
                    b.e.solve_in_place(rw);
                }
                // c r_q' + c Aw x_w + Aq r_q.
                for i in 0..n {
                    let aq = &b.aq[i * n..(i + 1) * n];
                    let aw = &b.aw[i * m..(i + 1) * m];
                    let mut s = 0.0;
                    for (a, x) in aw.iter().zip(rw.iter()) {
                        s += a * x;
                    }
                    let mut t = 0.0;
                    for (a, x) in aq.iter().zip(rq.iter()) {
                        t += a * x;
                    }
                    b.work[i] = c * (rv[i] + s) + t;
                }
                b.s.solve_in_place(&mut b.work);
                let inv_c = 1.0 / c;
                for i in 0..n {
                    rv[i] = b.work[i];
                    rq[i] = (rq[i] + rv[i]) * inv_c;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random second-order Jacobian: the block solve must give the dense solution.
    #[test]
    fn block_elimination_solves_the_same_system_as_the_dense_lu() {
        let (n, m) = (4, 3);
        let dim = 2 * n + m;
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut jac = DMat::zeros(dim, dim);
        for i in 0..n {
            jac[(i, n + i)] = 1.0;
            for j in 0..dim {
                jac[(n + i, j)] = 50.0 * next();
            }
        }
        for i in 0..m {
            for j in 0..m {
                jac[(2 * n + i, 2 * n + j)] = 20.0 * next();
            }
        }
        let r: Vec<f64> = (0..dim).map(|_| next()).collect();
        let c = 37.0;
        let mut dense = StepMatrix::new(dim, JacobianStructure::Dense);
        let mut block = StepMatrix::new(dim, JacobianStructure::SecondOrder { positions: n });
        assert!(matches!(block, StepMatrix::SecondOrder(_)));
        dense.factor(&jac, c).unwrap();
        block.factor(&jac, c).unwrap();
        let mut x_dense = r.clone();
        let mut x_block = r.clone();
        dense.solve_in_place(&mut x_dense);
        block.solve_in_place(&mut x_block);
        for (a, b) in x_dense.iter().zip(&x_block) {
            // Both are backward stable on a matrix of condition about 1e3: agreement to
            // 1e-12 in absolute terms for solutions of order 1e-2.
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        // And the residual of the block solution is small.
        for i in 0..dim {
            let mut row = c * x_block[i];
            for j in 0..dim {
                row -= jac[(i, j)] * x_block[j];
            }
            assert!((row - r[i]).abs() < 1e-12, "row {i}: {row} vs {}", r[i]);
        }
    }

    #[test]
    fn singular_blocks_are_reported() {
        // W = c I on the electrical block makes c I - Gw singular.
        let (n, m) = (1, 1);
        let mut jac = DMat::zeros(3, 3);
        jac[(0, 1)] = 1.0;
        jac[(2, 2)] = 2.0;
        let mut block = StepMatrix::new(2 * n + m, JacobianStructure::SecondOrder { positions: n });
        assert_eq!(block.factor(&jac, 2.0), Err(LuFailure::ZeroPivot));
    }
}
