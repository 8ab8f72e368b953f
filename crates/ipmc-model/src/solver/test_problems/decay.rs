//! Exponential decay, `y_i' = -lambda_i y_i`: the simplest problem with an exact solution,
//! for checking orders and the step controller on a spread of time scales.

use super::TestProblem;
use crate::solver::OdeSystem;

/// `y_i' = -lambda_i y_i`, `y_i(0) = 1`: exact `exp(-lambda_i t)`.
#[derive(Debug, Clone)]
pub struct ExponentialDecay {
    /// Decay rates `lambda_i`, 1/s.
    pub rates_per_s: Vec<f64>,
}

impl OdeSystem for ExponentialDecay {
    fn dim(&self) -> usize {
        self.rates_per_s.len()
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        for ((d, yi), l) in dy.iter_mut().zip(y).zip(&self.rates_per_s) {
            *d = -l * yi;
        }
    }
}

impl TestProblem for ExponentialDecay {
    fn name(&self) -> String {
        format!("exponential decay {:?} 1/s", self.rates_per_s)
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0; self.rates_per_s.len()]
    }
    fn default_end_s(&self) -> f64 {
        2.0
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        Some(self.rates_per_s.iter().map(|l| (-l * t).exp()).collect())
    }
}
