//! The Kepler two-body problem: nonlinear, smooth, with an exact solution through Kepler's
//! equation, for measuring orders of convergence.

use super::TestProblem;
use crate::solver::OdeSystem;

/// The Kepler two-body problem with eccentricity `e` (period 2 pi), started at the
/// pericentre; exact solution by Kepler's equation `E - e sin E = t`. Nonlinear and smooth,
/// for measuring orders of convergence.
#[derive(Debug, Clone)]
pub struct Kepler {
    /// Orbital eccentricity, 0 <= e < 1.
    pub eccentricity: f64,
}

impl OdeSystem for Kepler {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let r3 = r2 * r2.sqrt();
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = -y[0] / r3;
        dy[3] = -y[1] / r3;
    }
}

impl TestProblem for Kepler {
    fn name(&self) -> String {
        format!("Kepler e = {}", self.eccentricity)
    }
    fn initial_state(&self) -> Vec<f64> {
        self.exact(0.0).unwrap_or_default()
    }
    fn default_end_s(&self) -> f64 {
        5.0
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        let e = self.eccentricity;
        // Newton on E - e sin E = t, from E = t (converges for e < 1 in a few steps).
        let mut big_e = t;
        for _ in 0..50 {
            let d = (big_e - e * big_e.sin() - t) / (1.0 - e * big_e.cos());
            big_e -= d;
            if d.abs() < 1e-16 {
                break;
            }
        }
        let (s, c) = big_e.sin_cos();
        let k = (1.0 - e * e).sqrt();
        let denom = 1.0 - e * c;
        Some(vec![c - e, k * s, -s / denom, k * c / denom])
    }
}
