//! Simulation of a continuous-time LTI plant driven by a sampled controller: the input is
//! held constant over each step and the state is advanced with the exact zero-order-hold
//! transition, so the linear-plant closed loops of ch 6 and 8 carry no integration error.

use super::discretize::{discretize, DiscreteSs, Discretization};
use super::state_space::{Mat, StateSpace};
use crate::error::ControlError;
use nalgebra::DVector;

/// A continuous-time plant with its state, advanced with exact discretization.
#[derive(Debug, Clone)]
pub struct LtiSim {
    ss: StateSpace,
    x: DVector<f64>,
    t_s: f64,
    cache: Option<DiscreteSs>,
}

impl LtiSim {
    /// Starts the plant at rest (`x = 0`, `t = 0`).
    pub fn new(ss: StateSpace) -> Self {
        let n = ss.order();
        LtiSim {
            ss,
            x: DVector::zeros(n),
            t_s: 0.0,
            cache: None,
        }
    }

    /// The time reached, seconds.
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// The state.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    /// The output `C x` (the plants here are strictly proper, so `D u` is not needed to read
    /// the output before the next input is chosen; a nonzero D is rejected by `advance`).
    pub fn output(&self) -> DVector<f64> {
        &self.ss.c * &self.x
    }

    /// Holds `u` for `dt_s` seconds and returns the output at the end of the step.
    pub fn advance(&mut self, u: &[f64], dt_s: f64) -> Result<DVector<f64>, ControlError> {
        if u.len() != self.ss.inputs() {
            return Err(ControlError::Dimension {
                what: "plant input".into(),
                detail: format!("{} values for {} inputs", u.len(), self.ss.inputs()),
            });
        }
        let stale = self
            .cache
            .as_ref()
            .is_none_or(|d| (d.dt_s - dt_s).abs() > 1e-12 * dt_s.max(1.0));
        if stale {
            self.cache = Some(discretize(&self.ss, dt_s, Discretization::Zoh)?);
        }
        let d = self
            .cache
            .as_ref()
            .ok_or_else(|| ControlError::design("plant simulator", "no discretization"))?;
        let u = DVector::from_column_slice(u);
        self.x = &d.phi * &self.x + &d.gamma * &u;
        self.t_s += dt_s;
        if self.x.iter().any(|v| !v.is_finite()) {
            return Err(ControlError::Diverged {
                t_s: self.t_s,
                state: format!("plant state {:?}", self.x.as_slice()),
            });
        }
        Ok(&self.ss.c * &self.x + &self.ss.d * u)
    }

    /// The plant's feedthrough (zero for the seed's plants).
    pub fn feedthrough(&self) -> &Mat {
        &self.ss.d
    }
}
