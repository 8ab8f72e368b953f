//! Robertson's chemical kinetics: the classic very stiff problem, with a conserved sum and
//! the reference values of Hairer & Wanner at `t = 40`.

use super::TestProblem;
use crate::math::DMat;
use crate::solver::OdeSystem;

/// Robertson's chemical kinetics: `y1' = -0.04 y1 + 1e4 y2 y3`,
/// `y2' = 0.04 y1 - 1e4 y2 y3 - 3e7 y2^2`, `y3' = 3e7 y2^2`, `y(0) = (1, 0, 0)` on [0, 40].
/// Very stiff; `y1 + y2 + y3 = 1` is conserved.
#[derive(Debug, Clone, Default)]
pub struct Robertson {
    /// Provide the analytic Jacobian.
    pub analytic_jacobian: bool,
}

/// `y(40)` of [`Robertson`] to the ten digits quoted by Hairer & Wanner (Solving ODEs II,
/// sec IV.10); this crate's Rodas5P at rtol 1e-11 agrees to 2e-13 relative.
pub const ROBERTSON_REFERENCE_AT_40: [f64; 3] =
    [0.715_827_068_7, 9.185_534_764e-6, 0.284_163_745_7];

impl OdeSystem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let r1 = 0.04 * y[0];
        let r2 = 1e4 * y[1] * y[2];
        let r3 = 3e7 * y[1] * y[1];
        dy[0] = -r1 + r2;
        dy[1] = r1 - r2 - r3;
        dy[2] = r3;
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], jac: &mut DMat) -> bool {
        if !self.analytic_jacobian {
            return false;
        }
        jac[(0, 0)] = -0.04;
        jac[(0, 1)] = 1e4 * y[2];
        jac[(0, 2)] = 1e4 * y[1];
        jac[(1, 0)] = 0.04;
        jac[(1, 1)] = -1e4 * y[2] - 6e7 * y[1];
        jac[(1, 2)] = -1e4 * y[1];
        jac[(2, 0)] = 0.0;
        jac[(2, 1)] = 6e7 * y[1];
        jac[(2, 2)] = 0.0;
        true
    }
}

impl TestProblem for Robertson {
    fn name(&self) -> String {
        "Robertson".into()
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0, 0.0, 0.0]
    }
    fn default_end_s(&self) -> f64 {
        40.0
    }
    fn reference_at_end(&self) -> Vec<f64> {
        ROBERTSON_REFERENCE_AT_40.to_vec()
    }
}
