//! Prothero-Robinson: a stiff, non-autonomous problem with the exact solution `sin t`, which
//! exposes order reduction and wrong `df/dt` terms in Rosenbrock schemes.

use super::TestProblem;
use crate::solver::OdeSystem;

/// Prothero-Robinson: `y' = -lambda (y - sin t) + cos t`, `y(0) = 0`: exact `sin t`.
/// Non-autonomous and, for large `lambda`, stiff: it checks the `df/dt` terms.
#[derive(Debug, Clone)]
pub struct ProtheroRobinson {
    /// Stiffness `lambda`, 1/s.
    pub lambda_per_s: f64,
}

impl OdeSystem for ProtheroRobinson {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = -self.lambda_per_s * (y[0] - t.sin()) + t.cos();
    }
}

impl TestProblem for ProtheroRobinson {
    fn name(&self) -> String {
        format!("Prothero-Robinson lambda = {:e}", self.lambda_per_s)
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![0.0]
    }
    fn default_end_s(&self) -> f64 {
        3.0
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        Some(vec![t.sin()])
    }
}
