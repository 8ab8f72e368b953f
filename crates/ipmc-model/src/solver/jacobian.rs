//! Finite-difference Jacobian `df/dy` and time derivative `df/dt` for the Rosenbrock-W
//! method.
//!
//! A W-method keeps its order for any matrix in place of the exact Jacobian (Steihaug &
//! Wolfbrandt 1979; Hairer & Wanner, Solving ODEs II, sec IV.7), so forward differences
//! with the increment of Hairer's RADAU5, `delta_j = sqrt(eps * max(1e-5, |y_j|))`, are
//! accurate enough, and one Jacobian may be reused over many steps.

use super::OdeSystem;
use crate::math::DMat;

/// Scratch space of the finite differences (allocated once).
#[derive(Debug, Clone)]
pub(crate) struct FiniteDifference {
    y: Vec<f64>,
    f: Vec<f64>,
}

impl FiniteDifference {
    pub(crate) fn new(dim: usize) -> Self {
        Self {
            y: vec![0.0; dim],
            f: vec![0.0; dim],
        }
    }

    /// Writes `df/dy` at `(t, y)` into `jac` by forward differences from `f0 = f(t, y)`.
    /// Returns the number of right-hand-side evaluations (`dim`).
    pub(crate) fn jacobian<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f0: &[f64],
        jac: &mut DMat,
    ) -> usize {
        let n = y.len();
        self.y.copy_from_slice(y);
        for j in 0..n {
            let yj = y[j];
            let delta = (f64::EPSILON * yj.abs().max(1e-5)).sqrt();
            self.y[j] = yj + delta;
            // The increment actually represented in floating point.
            let delta = self.y[j] - yj;
            sys.rhs(t, &self.y, &mut self.f);
            let inv = 1.0 / delta;
            let mut col = jac.column_mut(j);
            for i in 0..n {
                col[i] = (self.f[i] - f0[i]) * inv;
            }
            self.y[j] = yj;
        }
        n
    }

    /// Writes `df/dt` at `(t, y)` into `dfdt` by a one-sided difference from
    /// `f0 = f(t, y)`: forward, or backward when the forward probe would pass `t_max` (the
    /// end of the current interval, where the input may jump). The system may compute the
    /// difference itself ([`OdeSystem::time_difference`]). Returns the number of
    /// right-hand-side evaluations (1, or 0 when the system did it).
    pub(crate) fn time_derivative<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f0: &[f64],
        dfdt: &mut [f64],
        t_max: f64,
    ) -> usize {
        let delta = (f64::EPSILON * t.abs().max(1e-5)).sqrt();
        let t1 = if t + delta <= t_max {
            t + delta
        } else {
            t - delta
        };
        let delta = t1 - t;
        if sys.time_difference(t, t1, y, f0, dfdt) {
            return 0;
        }
        sys.rhs(t1, y, &mut self.f);
        let inv = 1.0 / delta;
        for ((d, f1), f0) in dfdt.iter_mut().zip(&self.f).zip(f0) {
            *d = (f1 - f0) * inv;
        }
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f = (y0^2 sin t, y0 y1 + t^2)`, with `df/dy = [[2 y0 sin t, 0], [y1, y0]]` and
    /// `df/dt = (y0^2 cos t, 2 t)`.
    struct Quadratic;

    impl OdeSystem for Quadratic {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[0] * y[0] * t.sin();
            dy[1] = y[0] * y[1] + t * t;
        }
    }

    #[test]
    fn differences_match_the_analytic_derivatives() {
        let (t, y) = (0.7, [1.3, -0.4]);
        let mut f0 = [0.0; 2];
        Quadratic.rhs(t, &y, &mut f0);
        let mut fd = FiniteDifference::new(2);
        let mut jac = DMat::zeros(2, 2);
        assert_eq!(fd.jacobian(&mut Quadratic, t, &y, &f0, &mut jac), 2);
        let exact = [[2.0 * y[0] * t.sin(), 0.0], [y[1], y[0]]];
        for i in 0..2 {
            for j in 0..2 {
                assert!(
                    (jac[(i, j)] - exact[i][j]).abs() < 1e-7,
                    "J[{i}][{j}] = {} vs {}",
                    jac[(i, j)],
                    exact[i][j]
                );
            }
        }
        let mut dfdt = [0.0; 2];
        fd.time_derivative(&mut Quadratic, t, &y, &f0, &mut dfdt, f64::INFINITY);
        assert!((dfdt[0] - y[0] * y[0] * t.cos()).abs() < 1e-7);
        // The backward difference, used right before the end of an interval.
        fd.time_derivative(&mut Quadratic, t, &y, &f0, &mut dfdt, t);
        assert!((dfdt[0] - y[0] * y[0] * t.cos()).abs() < 1e-7);
        assert!((dfdt[1] - 2.0 * t).abs() < 1e-7);
    }
}
