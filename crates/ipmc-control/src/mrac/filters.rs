//! Banks of identical SISO filters advanced with exact zero-order-hold steps: the
//! input/output filters `A(s)/Lambda(s)` of eq 8.19 (whose states are `[z, z', z'']` of
//! `z = u/Lambda(s)`, exactly the entries of `A(s) = [I, Is, Is^2]^T` applied to `u`), the
//! filters `L^{-1}(s)` of eq 8.30-8.31, the reference model `W_m` of eq 8.10-8.11 and the bias
//! prefilter.

use crate::error::ControlError;
use crate::lti::{discretize, DiscreteSs, Discretization, StateSpace};
use nalgebra::DVector;

/// `channels` copies of one SISO filter.
#[derive(Debug, Clone)]
pub struct FilterBank {
    ss: StateSpace,
    sampled: Option<DiscreteSs>,
    states: Vec<DVector<f64>>,
}

impl FilterBank {
    /// A bank of `channels` filters realizing `ss` (SISO), at rest.
    pub fn new(ss: StateSpace, channels: usize) -> Self {
        let n = ss.order();
        FilterBank {
            ss,
            sampled: None,
            states: vec![DVector::zeros(n); channels],
        }
    }

    /// Number of states of one filter.
    pub fn order(&self) -> usize {
        self.ss.order()
    }

    /// The state of channel `k`.
    pub fn state(&self, k: usize) -> &DVector<f64> {
        &self.states[k]
    }

    /// The output `C x` of channel `k` (the filters here are strictly proper).
    pub fn output(&self, k: usize) -> f64 {
        (&self.ss.c * &self.states[k])[(0, 0)]
    }

    /// Holds `inputs[k]` on channel `k` for `dt_s` seconds.
    pub fn advance(&mut self, inputs: &[f64], dt_s: f64) -> Result<(), ControlError> {
        if inputs.len() != self.states.len() {
            return Err(ControlError::Dimension {
                what: "filter bank".into(),
                detail: format!("{} inputs for {} channels", inputs.len(), self.states.len()),
            });
        }
        let stale = self
            .sampled
            .as_ref()
            .is_none_or(|d| (d.dt_s - dt_s).abs() > 1e-9 * dt_s);
        if stale {
            self.sampled = Some(discretize(&self.ss, dt_s, Discretization::Zoh)?);
        }
        let d = self
            .sampled
            .as_ref()
            .ok_or_else(|| ControlError::design("mrac", "filter not sampled"))?;
        for (x, &u) in self.states.iter_mut().zip(inputs) {
            let next = &d.phi * &*x + d.gamma.column(0) * u;
            *x = next;
        }
        Ok(())
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        for x in &mut self.states {
            x.fill(0.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::{Poly, Tf};

    #[test]
    fn canonical_states_are_derivatives_of_the_filtered_input() {
        // 1/Lambda with Lambda = (s + 1)^3: for a unit step, z = 1 - e^-t (1 + t + t^2/2),
        // z' = e^-t t^2/2.
        let lam = Poly::from_roots(&[crate::lti::C64::new(-1.0, 0.0); 3], 1.0);
        let ss =
            StateSpace::from_tf(&Tf::new(Poly::constant(1.0), lam).unwrap(), "1/Lambda").unwrap();
        let mut b = FilterBank::new(ss, 2);
        for _ in 0..200 {
            b.advance(&[1.0, 0.0], 0.01).unwrap();
        }
        let t: f64 = 2.0;
        let z = 1.0 - (-t).exp() * (1.0 + t + t * t / 2.0);
        let dz = (-t).exp() * t * t / 2.0;
        assert!((b.state(0)[0] - z).abs() < 1e-12);
        assert!((b.state(0)[1] - dz).abs() < 1e-12);
        assert_eq!(b.state(1)[0], 0.0);
    }
}
