//! The nonlinear simulator of `ipmc-model` (the vehicle of ch 4, eq 4.16) as a [`Vehicle`]:
//! each command becomes the drive `V = B + A sin(2 pi f t)` saturated at the fin's voltage
//! limit (eq 5.5), installed at the control instant (the integrator restarts there).

use super::vehicle::Vehicle;
use crate::controller::Command;
use crate::error::ControlError;
use ipmc_model::sim::Simulator;
use ipmc_model::{Sample, SineDrive};
use std::sync::Arc;

/// A simulated vehicle driven by a controller.
#[derive(Debug)]
pub struct SimVehicle {
    sim: Simulator,
    limit_v: f64,
}

impl SimVehicle {
    /// Wraps a simulator; `limit_v` is the saturation of the fin voltage (5 V in ch 5).
    pub fn new(sim: Simulator, limit_v: f64) -> Self {
        SimVehicle { sim, limit_v }
    }

    /// The simulator (integrator statistics, the model).
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The simulator, mutably.
    pub fn simulator_mut(&mut self) -> &mut Simulator {
        &mut self.sim
    }
}

impl Vehicle for SimVehicle {
    type Sample = Sample;

    fn t_s(&self) -> f64 {
        self.sim.t_s()
    }

    fn apply(&mut self, c: &Command) -> Result<(), ControlError> {
        self.sim.set_input(Arc::new(SineDrive {
            amplitude_v: c.amplitude_v,
            bias_v: c.bias_v,
            frequency_hz: c.frequency_hz,
            limit_v: self.limit_v,
        }));
        Ok(())
    }

    fn advance(
        &mut self,
        t_end_s: f64,
        rate_hz: f64,
        on_sample: &mut dyn FnMut(&Sample),
    ) -> Result<(), ControlError> {
        self.sim
            .advance_sampled(t_end_s, Some(rate_hz), on_sample)
            .map_err(|e| ControlError::Simulation {
                t_s: self.sim.t_s(),
                message: e.to_string(),
            })
    }

    fn observe(s: &Sample) -> (f64, f64, f64) {
        (s.t_s, s.speed_mps, s.heading_rad)
    }
}
