//! `y' = y^2` blowing up at `t = 1`: the integrators must detect divergence and report the
//! time, never return a value past the singularity.

use super::TestProblem;
use crate::solver::OdeSystem;

/// `y' = y^2`, `y(0) = 1`: `y = 1 / (1 - t)` blows up at `t = 1`. An integrator must stop
/// with an error naming a time close to 1, never return a value past it.
#[derive(Debug, Clone, Default)]
pub struct BlowUp;

impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[0] * y[0];
    }
}

impl TestProblem for BlowUp {
    fn name(&self) -> String {
        "blow-up y' = y^2".into()
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0]
    }
    fn default_end_s(&self) -> f64 {
        2.0
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        (t < 1.0).then(|| vec![1.0 / (1.0 - t)])
    }
}
