//! Van der Pol with `mu = 1000` (problem VDPOL of the IVP test set): very stiff relaxation
//! oscillations, with its published reference solution at `t = 2`.

use super::TestProblem;
use crate::math::DMat;
use crate::solver::OdeSystem;

/// Van der Pol in the scaled form of the IVP test set (problem VDPOL): `y1' = y2`,
/// `y2' = ((1 - y1^2) y2 - y1) / eps`, `y(0) = (2, 0)` on [0, 2]. With `eps = 1e-6` it is
/// `x'' - mu (1 - x^2) x' + x = 0` with `mu = 1000` on the slow time scale `t / mu`.
#[derive(Debug, Clone)]
pub struct VanDerPol {
    /// `eps = 1 / mu^2`.
    pub epsilon: f64,
    /// Provide the analytic Jacobian (otherwise the solver differentiates numerically).
    pub analytic_jacobian: bool,
}

impl VanDerPol {
    /// `mu = 1000`: `eps = 1e-6`, the stiff case with a published reference solution.
    pub fn stiff() -> Self {
        Self {
            epsilon: 1e-6,
            analytic_jacobian: false,
        }
    }
}

/// `y(2)` of [`VanDerPol::stiff`], the reference solution of problem VDPOL in the Test Set
/// for IVP Solvers (F. Mazzia, C. Magherini et al., University of Bari).
pub const VAN_DER_POL_REFERENCE_AT_2: [f64; 2] = [1.706_167_732_170_469, -0.892_809_701_024_812_5];

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.epsilon;
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], jac: &mut DMat) -> bool {
        if !self.analytic_jacobian {
            return false;
        }
        jac[(0, 0)] = 0.0;
        jac[(0, 1)] = 1.0;
        jac[(1, 0)] = (-2.0 * y[0] * y[1] - 1.0) / self.epsilon;
        jac[(1, 1)] = (1.0 - y[0] * y[0]) / self.epsilon;
        true
    }
}

impl TestProblem for VanDerPol {
    fn name(&self) -> String {
        format!("Van der Pol eps = {:e}", self.epsilon)
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![2.0, 0.0]
    }
    fn default_end_s(&self) -> f64 {
        2.0
    }
    fn reference_at_end(&self) -> Vec<f64> {
        VAN_DER_POL_REFERENCE_AT_2.to_vec()
    }
}
