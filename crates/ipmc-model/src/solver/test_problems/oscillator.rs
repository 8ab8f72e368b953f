//! The harmonic oscillator: a conserved energy and an exact `cos(omega t)`, the shape of one
//! lightly damped beam mode of the fin (eq 4.9) with its damping removed.

use super::TestProblem;
use crate::solver::OdeSystem;

/// `x'' = -omega^2 x`, `x(0) = 1`, `x'(0) = 0`: exact `cos(omega t)`; the energy
/// `(v^2 + omega^2 x^2) / 2` is conserved.
#[derive(Debug, Clone)]
pub struct HarmonicOscillator {
    /// Angular frequency, rad/s.
    pub omega_rad_s: f64,
}

impl HarmonicOscillator {
    /// Energy per unit mass of the state `[x, v]`.
    pub fn energy(&self, y: &[f64]) -> f64 {
        0.5 * (y[1] * y[1] + self.omega_rad_s * self.omega_rad_s * y[0] * y[0])
    }
}

impl OdeSystem for HarmonicOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -self.omega_rad_s * self.omega_rad_s * y[0];
    }
}

impl TestProblem for HarmonicOscillator {
    fn name(&self) -> String {
        format!("harmonic oscillator {} rad/s", self.omega_rad_s)
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0, 0.0]
    }
    fn default_end_s(&self) -> f64 {
        10.0
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        let w = self.omega_rad_s;
        Some(vec![(w * t).cos(), -w * (w * t).sin()])
    }
}
