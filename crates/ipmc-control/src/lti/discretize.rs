//! Discretization of continuous-time models for a controller that runs at a fixed step, and
//! for the exact simulation of a linear plant between controller samples.
//!
//! - Zero-order hold: `Phi = e^{A dt}`, `Gamma = int_0^dt e^{A t} dt B`, both read off the
//!   exponential of the augmented matrix `[[A, B], [0, 0]] dt` (exact for piecewise-constant
//!   inputs, which is what a sampled controller applies).
//! - Tustin (bilinear): `s = (2/dt) (z - 1)/(z + 1)`; it maps stable to stable and keeps the
//!   integrators of the decoupling controller of eq 6.18 as discrete integrators.

use super::state_space::{Mat, StateSpace};
use crate::error::ControlError;
use serde::{Deserialize, Serialize};

/// How a continuous-time controller is turned into a discrete-time one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Discretization {
    /// Bilinear transform (the default for controllers).
    #[default]
    Tustin,
    /// Zero-order hold on the controller's input.
    Zoh,
}

/// A discrete-time model `x[k+1] = Phi x[k] + Gamma u[k], y[k] = H x[k] + J u[k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteSs {
    /// State transition.
    pub phi: Mat,
    /// Input matrix.
    pub gamma: Mat,
    /// Output matrix.
    pub h: Mat,
    /// Feedthrough.
    pub j: Mat,
    /// The sample time the model was built for, seconds.
    pub dt_s: f64,
}

/// Discretizes `ss` at the sample time `dt_s`.
pub fn discretize(
    ss: &StateSpace,
    dt_s: f64,
    method: Discretization,
) -> Result<DiscreteSs, ControlError> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(ControlError::invalid(
            "dt_s",
            dt_s,
            "the sample time must be positive and finite",
        ));
    }
    let n = ss.order();
    let m = ss.inputs();
    match method {
        Discretization::Zoh => {
            let mut aug = Mat::zeros(n + m, n + m);
            aug.view_mut((0, 0), (n, n)).copy_from(&(&ss.a * dt_s));
            aug.view_mut((0, n), (n, m)).copy_from(&(&ss.b * dt_s));
            let e = aug.exp();
            if e.iter().any(|x| !x.is_finite()) {
                return Err(ControlError::Diverged {
                    t_s: dt_s,
                    state: "the matrix exponential of A dt overflowed (a pole is far too fast for this step)".into(),
                });
            }
            Ok(DiscreteSs {
                phi: e.view((0, 0), (n, n)).into_owned(),
                gamma: e.view((0, n), (n, m)).into_owned(),
                h: ss.c.clone(),
                j: ss.d.clone(),
                dt_s,
            })
        }
        Discretization::Tustin => {
            let id = Mat::identity(n, n);
            let half = &ss.a * (dt_s / 2.0);
            let left = &id - &half;
            let inv = left.try_inverse().ok_or_else(|| ControlError::Singular {
                name: "I - A dt/2".into(),
                reason: format!(
                    "the Tustin transform needs 2/dt = {} not to be a pole",
                    2.0 / dt_s
                ),
            })?;
            let phi = &inv * (&id + &half);
            let gamma = &inv * &ss.b * dt_s;
            let h = &ss.c * &inv;
            let j = &ss.d + &ss.c * &inv * &ss.b * (dt_s / 2.0);
            Ok(DiscreteSs {
                phi,
                gamma,
                h,
                j,
                dt_s,
            })
        }
    }
}

impl DiscreteSs {
    /// Number of states.
    pub fn order(&self) -> usize {
        self.phi.nrows()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::poly::C64;
    use crate::lti::tf::Tf;

    #[test]
    fn zoh_of_first_order_lag_is_exact() {
        let g = Tf::from_descending(&[2.0], &[1.0, 0.5]).unwrap();
        let ss = StateSpace::from_tf(&g, "g").unwrap();
        let d = discretize(&ss, 0.1, Discretization::Zoh).unwrap();
        let phi = (-0.05f64).exp();
        assert!((d.phi[(0, 0)] - phi).abs() < 1e-14);
        // Step response: y[k] = 4 (1 - phi^k).
        let mut x = 0.0;
        for _ in 0..10 {
            x = d.phi[(0, 0)] * x + d.gamma[(0, 0)];
        }
        let y = d.h[(0, 0)] * x;
        assert!((y - 4.0 * (1.0 - phi.powi(10))).abs() < 1e-12);
    }

    #[test]
    fn tustin_matches_bilinear_substitution() {
        let g = Tf::from_descending(&[2.0, 1.0, 3.0], &[1.0, 2.8, 0.0]).unwrap();
        let ss = StateSpace::from_tf(&g, "d").unwrap();
        let dt = 0.05;
        let d = discretize(&ss, dt, Discretization::Tustin).unwrap();
        let z = C64::new(0.3, 0.8);
        let s = (z - 1.0) / (z + 1.0) * (2.0 / dt);
        let n = d.order();
        let m = DMatrixC::from_fn(
            n,
            n,
            |i, k| if i == k { z } else { C64::new(0.0, 0.0) } - C64::new(d.phi[(i, k)], 0.0),
        );
        let x = m.lu().solve(&d.gamma.map(|v| C64::new(v, 0.0))).unwrap();
        let hz = (d.h.map(|v| C64::new(v, 0.0)) * x)[(0, 0)] + d.j[(0, 0)];
        assert!((hz - g.eval(s)).norm() < 1e-10);
    }

    type DMatrixC = nalgebra::DMatrix<C64>;
}
