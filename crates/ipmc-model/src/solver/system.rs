//! The interface between a model and the integrators: `y' = f(t, y)`.
//!
//! The vehicle model of eq 4.9 with the electromechanics of eq 2.11 (state
//! `[q, q', Z]`, 6n + 6 entries) implements this trait; so do the reference problems in
//! [`super::test_problems`].

use crate::math::DMat;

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
}
