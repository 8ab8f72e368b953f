//! The interface between a model and the integrators: `y' = f(t, y)`.
//!
//! The vehicle model of eq 4.9 with the electromechanics of eq 2.11 (state
//! `[q, q', Z]`, 6n + 6 entries) implements this trait; so do the reference problems in
//! [`super::test_problems`].

use crate::math::DMat;

/// Block structure of the Jacobian `df/dy` that the Rosenbrock schemes may exploit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JacobianStructure {
    /// Nothing known: the stage matrix is factorized as a whole.
    #[default]
    Dense,
    /// A mechanical system written as a first-order one: `y = [q, q', w]` with `q` and
    /// `q'` of length `positions`, `dq/dt = q'` exactly, and `dw/dt` independent of `q`
    /// and `q'` (the fin's electrical states). The stage matrix is then solved by block
    /// elimination with an `N x N` and an `m x m` factorization (`solver/linear.rs`); the
    /// Jacobian's other blocks are never read.
    SecondOrder {
        /// Number of generalized coordinates `N`.
        positions: usize,
    },
}

/// A first-order system of ordinary differential equations `y' = f(t, y)`.
pub trait OdeSystem {
    /// Number of state entries.
    fn dim(&self) -> usize;

    /// Writes `dy = f(t, y)`. `&mut self` lets the system keep scratch buffers, so that no
    /// call allocates.
    fn rhs(&mut self, t_s: f64, y: &[f64], dy: &mut [f64]);

    /// Optional analytic Jacobian `df/dy` written into `jac` (`dim x dim`). Return `false`
    /// (the default) to let the solver use finite differences.
    fn jacobian(&mut self, _t_s: f64, _y: &[f64], _jac: &mut DMat) -> bool {
        false
    }

    /// Like [`OdeSystem::jacobian`], with `f0 = f(t_s, y)` in hand (a mechanical model
    /// needs its accelerations for the position derivatives). The default ignores `f0`.
    fn jacobian_at(&mut self, t_s: f64, y: &[f64], _f0: &[f64], jac: &mut DMat) -> bool {
        self.jacobian(t_s, y, jac)
    }

    /// The cost of one [`OdeSystem::jacobian_at`] in right-hand-side evaluations, for the
    /// Jacobian reuse policy of the Rosenbrock schemes (default: `dim`, the price of
    /// finite differences).
    fn jacobian_cost_rhs(&self) -> f64 {
        self.dim() as f64
    }

    /// The block structure of `df/dy` (default: none). A system that declares
    /// [`JacobianStructure::SecondOrder`] promises the zero and identity blocks exactly.
    fn jacobian_structure(&self) -> JacobianStructure {
        JacobianStructure::Dense
    }

    /// Optional cheap time derivative: write the one-sided difference
    /// `(f(t_probe_s, y) - f0) / (t_probe_s - t_s)` into `dfdt`, where `f0 = f(t_s, y)`
    /// and `t_probe_s` (before or after `t_s`, chosen by the solver so that no input jump
    /// is crossed) is where the difference looks. A system whose time dependence sits in a
    /// few entries (the fin: only the drive voltage) can do this without a whole
    /// right-hand side. Return `false` (the default) to let the solver evaluate `f` at
    /// `t_probe_s`.
    fn time_difference(
        &mut self,
        _t_s: f64,
        _t_probe_s: f64,
        _y: &[f64],
        _f0: &[f64],
        _dfdt: &mut [f64],
    ) -> bool {
        false
    }
}
