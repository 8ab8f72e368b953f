//! Continuous-time state-space models `x' = A x + B u, y = C x + D u`: the controllable
//! canonical realization of a SISO transfer function, the realization of a transfer-function
//! matrix by combining per-entry realizations, and the Markov parameters and observability
//! index that eq 8.7-8.8 use.

use super::poly::C64;
use super::tf::Tf;
use super::tf_matrix::TfMatrix;
use crate::error::ControlError;
use nalgebra::DMatrix;

/// A dense dynamically sized real matrix.
pub type Mat = DMatrix<f64>;

/// A continuous-time linear time-invariant system.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix, `n x n`.
    pub a: Mat,
    /// Input matrix, `n x m`.
    pub b: Mat,
    /// Output matrix, `p x n`.
    pub c: Mat,
    /// Feedthrough, `p x m`.
    pub d: Mat,
}

impl StateSpace {
    /// Builds and checks dimensions.
    pub fn new(a: Mat, b: Mat, c: Mat, d: Mat) -> Result<Self, ControlError> {
        let n = a.nrows();
        let ok = a.ncols() == n
            && b.nrows() == n
            && c.ncols() == n
            && d.nrows() == c.nrows()
            && d.ncols() == b.ncols();
        if !ok {
            return Err(ControlError::Dimension {
                what: "state-space model".into(),
                detail: format!(
                    "A {}x{}, B {}x{}, C {}x{}, D {}x{}",
                    a.nrows(),
                    a.ncols(),
                    b.nrows(),
                    b.ncols(),
                    c.nrows(),
                    c.ncols(),
                    d.nrows(),
                    d.ncols()
                ),
            });
        }
        Ok(StateSpace { a, b, c, d })
    }

    /// A static gain matrix (no states).
    pub fn gain(d: Mat) -> Self {
        let (p, m) = d.shape();
        StateSpace {
            a: Mat::zeros(0, 0),
            b: Mat::zeros(0, m),
            c: Mat::zeros(p, 0),
            d,
        }
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }

    /// The controllable canonical realization of a proper SISO transfer function: with the
    /// denominator made monic, `s^n + a_{n-1} s^{n-1} + ... + a_0`, the state is
    /// `[z, z', ..., z^{(n-1)}]` of `z = u/den`, and the output reads the numerator off it.
    pub fn from_tf(g: &Tf, name: &str) -> Result<Self, ControlError> {
        if !g.is_proper() {
            return Err(ControlError::NotProper {
                name: name.to_string(),
                num_degree: g.num().degree().unwrap_or(0),
                den_degree: g.den().degree().unwrap_or(0),
                hint: "only proper transfer functions have a state-space realization".into(),
            });
        }
        if g.is_zero() {
            return Ok(StateSpace::gain(Mat::zeros(1, 1)));
        }
        let n = g.den().degree().unwrap_or(0);
        let lead = g.den().leading();
        let den: Vec<f64> = (0..=n).map(|k| g.den().coeff(k) / lead).collect();
        let num: Vec<f64> = (0..=n).map(|k| g.num().coeff(k) / lead).collect();
        // Split off the feedthrough so the remainder is strictly proper.
        let d = num[n];
        let mut a = Mat::zeros(n, n);
        for k in 0..n.saturating_sub(1) {
            a[(k, k + 1)] = 1.0;
        }
        for k in 0..n {
            a[(n - 1, k)] = -den[k];
        }
        let mut b = Mat::zeros(n, 1);
        if n > 0 {
            b[(n - 1, 0)] = 1.0;
        }
        let c = Mat::from_fn(1, n, |_, k| num[k] - d * den[k]);
        Ok(StateSpace {
            a,
            b,
            c,
            d: Mat::from_element(1, 1, d),
        })
    }

    /// A realization of a transfer-function matrix: each nonzero entry `(i, j)` is realized
    /// on its own (controllable canonical form) and the blocks are stacked, entry `(i, j)`
    /// driven by input `j` and read by output `i`. The result is generally not minimal:
    /// follow it with [`StateSpace::minimal`] (eq 8.5 asks for the minimal one).
    pub fn from_tf_matrix(g: &TfMatrix, name: &str) -> Result<Self, ControlError> {
        let (p, m) = (g.rows(), g.cols());
        let mut blocks = Vec::new();
        let mut d = Mat::zeros(p, m);
        for i in 0..p {
            for j in 0..m {
                let e = g.get(i, j);
                if e.is_zero() {
                    continue;
                }
                let r = StateSpace::from_tf(e, &format!("{name}[{}{}]", i + 1, j + 1))?;
                d[(i, j)] = r.d[(0, 0)];
                if r.order() > 0 {
                    blocks.push((i, j, r));
                }
            }
        }
        let n: usize = blocks.iter().map(|(_, _, r)| r.order()).sum();
        let mut a = Mat::zeros(n, n);
        let mut b = Mat::zeros(n, m);
        let mut c = Mat::zeros(p, n);
        let mut off = 0;
        for (i, j, r) in &blocks {
            let k = r.order();
            a.view_mut((off, off), (k, k)).copy_from(&r.a);
            b.view_mut((off, *j), (k, 1)).copy_from(&r.b);
            c.view_mut((*i, off), (1, k)).copy_from(&r.c);
            off += k;
        }
        Ok(StateSpace { a, b, c, d })
    }

    /// The transfer matrix at a complex point, `C (sI - A)^{-1} B + D`.
    pub fn eval(&self, s: C64) -> Result<DMatrix<C64>, ControlError> {
        let n = self.order();
        let d = self.d.map(|x| C64::new(x, 0.0));
        if n == 0 {
            return Ok(d);
        }
        let m = DMatrix::<C64>::from_fn(n, n, |i, j| {
            let diag = if i == j { s } else { C64::new(0.0, 0.0) };
            diag - C64::new(self.a[(i, j)], 0.0)
        });
        let b = self.b.map(|x| C64::new(x, 0.0));
        let x = m.lu().solve(&b).ok_or_else(|| ControlError::Singular {
            name: "sI - A".into(),
            reason: format!("s = {s} is a pole of the system"),
        })?;
        Ok(self.c.map(|x| C64::new(x, 0.0)) * x + d)
    }

    /// The Markov parameter `C A^{k-1} B` (`k >= 1`); `C B` and `C A B` decide the relative
    /// degree and the high-frequency gain of eq 8.8.
    pub fn markov(&self, k: usize) -> Mat {
        let mut x = self.b.clone();
        for _ in 1..k {
            x = &self.a * x;
        }
        &self.c * x
    }

    /// The poles (eigenvalues of A).
    pub fn poles(&self) -> Vec<C64> {
        if self.order() == 0 {
            return Vec::new();
        }
        self.a.complex_eigenvalues().iter().copied().collect()
    }

    /// The observability matrix `[C; CA; ...; CA^{k-1}]` of eq 8.7.
    pub fn observability_matrix(&self, k: usize) -> Mat {
        let (p, n) = (self.outputs(), self.order());
        let mut o = Mat::zeros(p * k, n);
        let mut row = self.c.clone();
        for i in 0..k {
            o.view_mut((i * p, 0), (p, n)).copy_from(&row);
            row = &row * &self.a;
        }
        o
    }

    /// The observability index: the smallest `nu` for which `[C; ...; CA^{nu-1}]` has full
    /// column rank `n` (eq 8.7), or `None` when the system is not observable. The ranks are
    /// taken from an orthogonal Krylov basis of `span{C^T, A^T C^T, ...}`, not from the powers
    /// of A, which lose the slow modes next to a fast one (the pole at -1006 of eq 8.6).
    pub fn observability_index(&self, rel_tol: f64) -> Option<usize> {
        let n = self.order();
        if n == 0 {
            return Some(0);
        }
        let sizes =
            super::minreal::krylov_block_sizes(&self.a.transpose(), &self.c.transpose(), rel_tol);
        if sizes.iter().sum::<usize>() == n {
            Some(sizes.len())
        } else {
            None
        }
    }

    /// The dual system `(A^T, C^T, B^T, D^T)`.
    pub fn dual(&self) -> StateSpace {
        StateSpace {
            a: self.a.transpose(),
            b: self.c.transpose(),
            c: self.b.transpose(),
            d: self.d.transpose(),
        }
    }

    /// The state transformation `x = T z` applied to the model.
    pub fn transform(&self, t: &Mat, t_inv: &Mat) -> StateSpace {
        StateSpace {
            a: t_inv * &self.a * t,
            b: t_inv * &self.b,
            c: &self.c * t,
            d: self.d.clone(),
        }
    }

    /// Largest absolute entry of A, B, C (a scale for rank tolerances).
    pub fn scale(&self) -> f64 {
        [&self.a, &self.b, &self.c]
            .iter()
            .flat_map(|m| m.iter())
            .fold(0.0_f64, |acc, x| acc.max(x.abs()))
    }
}

/// The rank of `m`: singular values above `rel_tol` times the largest one.
pub fn numerical_rank(m: &Mat, rel_tol: f64) -> usize {
    if m.is_empty() {
        return 0;
    }
    let sv = m.clone().svd(false, false).singular_values;
    let max = sv.iter().fold(0.0_f64, |a, &x| a.max(x));
    if max == 0.0 {
        return 0;
    }
    sv.iter().filter(|&&x| x > rel_tol * max).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_realization_matches_transfer_function() {
        let g = Tf::from_descending(&[0.1098, 0.03278], &[1.0, 0.5738, 0.08212]).unwrap();
        let ss = StateSpace::from_tf(&g, "G22").unwrap();
        assert_eq!(ss.order(), 2);
        for s in [C64::new(0.0, 0.0), C64::new(0.1, 1.0), C64::new(-3.0, 0.5)] {
            let h = ss.eval(s).unwrap()[(0, 0)];
            assert!((h - g.eval(s)).norm() < 1e-12);
        }
        // A biproper function gets a feedthrough.
        let bi = Tf::from_descending(&[2.0, 1.0], &[1.0, 3.0]).unwrap();
        let ssb = StateSpace::from_tf(&bi, "bi").unwrap();
        assert!((ssb.d[(0, 0)] - 2.0).abs() < 1e-15);
        let s = C64::new(0.4, 0.2);
        assert!((ssb.eval(s).unwrap()[(0, 0)] - bi.eval(s)).norm() < 1e-12);
        // An improper one is refused with its name.
        let err = StateSpace::from_tf(&g.inv("G22").unwrap().mul(&g.inv("G22").unwrap()), "d22");
        assert!(matches!(err, Err(ControlError::NotProper { ref name, .. }) if name == "d22"));
    }

    #[test]
    fn markov_parameters_are_laurent_coefficients() {
        // G12 = -0.00094248 s/(s^2 + 0.5 s + 0.3948) = -0.00094248/s + 0.00047124/s^2 + ...
        let g = Tf::from_descending(&[-0.00094248, 0.0], &[1.0, 0.5, 0.3948]).unwrap();
        let ss = StateSpace::from_tf(&g, "G12").unwrap();
        assert!((ss.markov(1)[(0, 0)] + 0.00094248).abs() < 1e-15);
        assert!((ss.markov(2)[(0, 0)] - 0.00047124).abs() < 1e-15);
    }
}
