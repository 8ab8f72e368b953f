//! A small dense LU factorization with partial pivoting on a preallocated buffer.
//!
//! The Rosenbrock stages solve `(I / (h gamma) - J) u = r` several times per step with the
//! same matrix. The systems of ipmc are small (6n + 6 = 18..42 unknowns for n = 2..6 fin
//! elements), so a plain row-major Doolittle factorization beats any sparse or blocked
//! scheme, and owning the buffer keeps every step free of heap allocation.

/// Why a factorization failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LuFailure {
    /// A pivot was exactly zero: the matrix is singular.
    ZeroPivot,
    /// A pivot was NaN or infinite: the matrix holds non-finite entries.
    NonFinite,
}

/// An `n x n` matrix stored row-major, factorized in place as `P A = L U`.
#[derive(Debug, Clone)]
pub(crate) struct DenseLu {
    n: usize,
    /// Row-major storage; after [`DenseLu::factor`] it holds `L` (unit diagonal, below) and
    /// `U` (on and above the diagonal).
    a: Vec<f64>,
    /// LAPACK-style pivots: at elimination step `k`, row `k` was swapped with `piv[k]`.
    piv: Vec<usize>,
    /// Reciprocals of the pivots, so that the back substitution multiplies instead of
    /// dividing (a division's latency sits on the critical path of the substitution).
    inv_diag: Vec<f64>,
}

impl DenseLu {
    /// Allocates the buffers for an `n x n` system.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            a: vec![0.0; n * n],
            piv: vec![0; n],
            inv_diag: vec![0.0; n],
        }
    }

    /// Writes entry `(row, col)` of the matrix to be factorized.
    #[inline]
    pub(crate) fn set(&mut self, row: usize, col: usize, value: f64) {
        self.a[row * self.n + col] = value;
    }

    /// Factorizes the matrix written with [`DenseLu::set`] in place.
    pub(crate) fn factor(&mut self) -> Result<(), LuFailure> {
        let n = self.n;
        let a = &mut self.a;
        for k in 0..n {
            // Partial pivoting: the largest magnitude in column k at or below the diagonal.
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for i in (k + 1)..n {
                let v = a[i * n + k].abs();
                // A NaN is selected as the pivot so that it is reported below.
                if v > best || v.is_nan() {
                    best = v;
                    p = i;
                }
            }
            if !best.is_finite() {
                return Err(LuFailure::NonFinite);
            }
            if best == 0.0 {
                return Err(LuFailure::ZeroPivot);
            }
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let inv_pivot = 1.0 / a[k * n + k];
            self.inv_diag[k] = inv_pivot;
            for i in (k + 1)..n {
                let l = a[i * n + k] * inv_pivot;
                a[i * n + k] = l;
                if l != 0.0 {
                    // Split the borrow so the pivot row is read while row i is updated.
                    let (upper, lower) = a.split_at_mut(i * n);
                    let pivot_row = &upper[k * n + k + 1..k * n + n];
                    let row = &mut lower[k + 1..n];
                    for (r, u) in row.iter_mut().zip(pivot_row) {
                        *r -= l * u;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place with the factors of the last successful [`DenseLu::factor`].
    pub(crate) fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                b.swap(k, p);
            }
        }
        // Forward substitution with the unit lower triangle.
        for i in 1..n {
            let s = dot(&a[i * n..i * n + i], &b[..i]);
            b[i] -= s;
        }
        // Back substitution with the upper triangle.
        for i in (0..n).rev() {
            let s = dot(&a[i * n + i + 1..i * n + n], &b[i + 1..n]);
            b[i] = (b[i] - s) * self.inv_diag[i];
        }
    }
}

/// Dot product with four independent partial sums: a single running sum makes every
/// addition wait for the previous one, which dominated the cost of the triangular solves.
#[inline]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let xc = x.chunks_exact(4);
    let yc = y.chunks_exact(4);
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (xs, ys) in xc.zip(yc) {
        for k in 0..4 {
            acc[k] += xs[k] * ys[k];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (a, b) in xr.iter().zip(yr) {
        s += a * b;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(lu: &mut DenseLu, m: &[Vec<f64>]) {
        for (i, row) in m.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                lu.set(i, j, *v);
            }
        }
    }

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        // The (0, 0) entry is zero, so the factorization must swap rows.
        let m = vec![
            vec![0.0, 2.0, 1.0, -1.0],
            vec![3.0, -1.0, 0.5, 2.0],
            vec![1.0, 1.0, 4.0, 0.0],
            vec![-2.0, 0.0, 1.0, 5.0],
        ];
        let x_true = [1.5, -2.0, 0.25, 3.0];
        let mut b: Vec<f64> = m
            .iter()
            .map(|row| row.iter().zip(&x_true).map(|(a, x)| a * x).sum())
            .collect();
        let mut lu = DenseLu::new(4);
        load(&mut lu, &m);
        lu.factor().unwrap();
        lu.solve_in_place(&mut b);
        for (x, t) in b.iter().zip(&x_true) {
            assert!((x - t).abs() < 1e-13, "{x} vs {t}");
        }
    }

    #[test]
    fn a_random_system_solves_to_round_off() {
        // A deterministic pseudo-random 30 x 30 system (the size of a 4-element fin).
        let n = 30;
        let mut seed = 12345_u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let m: Vec<Vec<f64>> = (0..n).map(|_| (0..n).map(|_| next()).collect()).collect();
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut b: Vec<f64> = m
            .iter()
            .map(|row| row.iter().zip(&x_true).map(|(a, x)| a * x).sum())
            .collect();
        let mut lu = DenseLu::new(n);
        load(&mut lu, &m);
        lu.factor().unwrap();
        lu.solve_in_place(&mut b);
        let err = b
            .iter()
            .zip(&x_true)
            .map(|(x, t)| (x - t).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-11, "max error {err}");
    }

    #[test]
    fn singular_and_non_finite_matrices_are_reported() {
        let mut lu = DenseLu::new(2);
        load(&mut lu, &[vec![1.0, 2.0], vec![2.0, 4.0]]);
        assert_eq!(lu.factor(), Err(LuFailure::ZeroPivot));
        load(&mut lu, &[vec![f64::NAN, 1.0], vec![0.0, 1.0]]);
        assert_eq!(lu.factor(), Err(LuFailure::NonFinite));
    }
}
