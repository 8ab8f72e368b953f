//! The explicit Runge-Kutta pair of Dormand & Prince, order 5 with embedded order 4, and
//! its dense output of order 4 (Shampine 1986).
//!
//! Seven stages, the last one evaluated at the new point, so that it is the first stage of
//! the next step (FSAL): six right-hand sides per step. Coefficients from J. R. Dormand,
//! P. J. Prince, "A family of embedded Runge-Kutta formulae", J. Comput. Appl. Math. 6
//! (1980) 19-26, as tabulated in Hairer, Norsett & Wanner, Solving ODEs I, table II.5.2;
//! the dense-output coefficients `d_i` are those of the same book's code DOPRI5 (sec II.6).
//! Its stability region reaches about 3.3 along the imaginary axis, so for the fin the step
//! is bounded by `3.3 / omega_top`, about 1.7 ms at n = 2 and 0.4 ms at n = 4.

use super::{OdeSystem, SolverStats};

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];

const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];

/// `b - b_hat`: the fifth-order weights (row 7 of `A`) minus the fourth-order ones.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Dense-output weights of the quartic correction term.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Stage storage of the Dormand-Prince scheme.
#[derive(Debug, Clone)]
pub(crate) struct Dopri5 {
    dim: usize,
    /// The seven stage derivatives, one after the other.
    k: Vec<f64>,
    ystage: Vec<f64>,
}

impl Dopri5 {
    pub(crate) fn new(dim: usize) -> Self {
        Self {
            dim,
            k: vec![0.0; 7 * dim],
            ystage: vec![0.0; dim],
        }
    }

    /// Order of the local error estimate plus one, for the step-size controller.
    pub(crate) fn controller_k(&self) -> usize {
        5
    }

    /// One attempted step of size `h` from `(t, y)` with `f0 = f(t, y)`; `f` is never
    /// evaluated after `t_cap` (see [`super::Integrator::step`]).
    pub(crate) fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        t_cap: f64,
        y: &[f64],
        f0: &[f64],
        h: f64,
        y_new: &mut [f64],
        err: &mut [f64],
        stats: &mut SolverStats,
    ) {
        let n = self.dim;
        self.k[..n].copy_from_slice(f0);
        for i in 1..7 {
            let (done, rest) = self.k.split_at_mut(i * n);
            self.ystage.copy_from_slice(y);
            for j in 0..i {
                let aij = A[i][j] * h;
                if aij != 0.0 {
                    for (ys, kj) in self.ystage.iter_mut().zip(&done[j * n..(j + 1) * n]) {
                        *ys += aij * kj;
                    }
                }
            }
            let ti = (t + C[i] * h).min(t_cap);
            if i == 6 {
                // Stage 7 sits at the new point; its input is the fifth-order solution.
                y_new.copy_from_slice(&self.ystage);
            }
            sys.rhs(ti, &self.ystage, &mut rest[..n]);
            stats.rhs_evals += 1;
        }
        err.fill(0.0);
        for (j, ej) in E.iter().enumerate() {
            if *ej != 0.0 {
                let w = ej * h;
                for (e, kj) in err.iter_mut().zip(&self.k[j * n..(j + 1) * n]) {
                    *e += w * kj;
                }
            }
        }
    }

    /// The derivative at the new point of the last attempt (stage 7).
    pub(crate) fn end_derivative(&self) -> &[f64] {
        &self.k[6 * self.dim..]
    }

    /// Writes the quartic dense-output coefficient `h sum d_i k_i` of the last attempt.
    pub(crate) fn dense_quartic(&self, h: f64, out: &mut [f64]) {
        let n = self.dim;
        out.fill(0.0);
        for (j, dj) in D.iter().enumerate() {
            if *dj != 0.0 {
                let w = dj * h;
                for (o, kj) in out.iter_mut().zip(&self.k[j * n..(j + 1) * n]) {
                    *o += w * kj;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tableau_rows_sum_to_their_nodes_and_weights_are_consistent() {
        for i in 0..7 {
            let s: f64 = A[i].iter().sum();
            assert!((s - C[i]).abs() < 1e-14, "row {i}: {s} vs {}", C[i]);
        }
        // The error weights of a consistent pair sum to zero; the fifth-order weights
        // integrate t^0..t^4 exactly.
        assert!(E.iter().sum::<f64>().abs() < 1e-16);
        for p in 0..5 {
            let q: f64 = (0..6).map(|j| A[6][j] * C[j].powi(p)).sum();
            assert!(
                (q - 1.0 / (p as f64 + 1.0)).abs() < 1e-14,
                "quadrature p={p}"
            );
        }
        // The dense output leaves the end points alone: sum d_i = 0.
        assert!(D.iter().sum::<f64>().abs() < 1e-14);
    }
}
