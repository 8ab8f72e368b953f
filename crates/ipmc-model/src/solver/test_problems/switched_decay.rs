//! A first-order lag under a step input: the shape of the RC charge model (eq 2.1) under a
//! voltage step, with a kink where a caller must restart the integrator.

use super::TestProblem;
use crate::solver::OdeSystem;

/// `y' = -y / tau + u(t) / tau` with an input `u` that steps from 0 to 1 at `t_switch_s`:
/// the shape of an RC charge model (eq 2.1) under a voltage step. Exact solution known;
/// the kink at `t_switch_s` is where a caller must call [`Integrator::restart`](crate::solver::Integrator::restart).
#[derive(Debug, Clone)]
pub struct SwitchedDecay {
    /// Time constant, s.
    pub tau_s: f64,
    /// Instant of the input step, s.
    pub t_switch_s: f64,
}

impl OdeSystem for SwitchedDecay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let u = if t >= self.t_switch_s { 1.0 } else { 0.0 };
        dy[0] = (u - y[0]) / self.tau_s;
    }
}

impl TestProblem for SwitchedDecay {
    fn name(&self) -> String {
        format!("switched decay tau = {} s", self.tau_s)
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![0.5]
    }
    fn default_end_s(&self) -> f64 {
        2.0 * self.t_switch_s
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        let y_switch = 0.5 * (-self.t_switch_s / self.tau_s).exp();
        Some(vec![if t < self.t_switch_s {
            0.5 * (-t / self.tau_s).exp()
        } else {
            1.0 + (y_switch - 1.0) * (-(t - self.t_switch_s) / self.tau_s).exp()
        }])
    }
}
