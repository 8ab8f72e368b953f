//! The nonlinear simulator of `ipmc-model` (the vehicle of ch 4, eq 4.16) as a [`Vehicle`]:
//! each command becomes the drive `V = B + A sin(2 pi f t)` saturated at the fin's voltage
//! limit (eq 5.5), installed at the control instant (the integrator restarts there).
//!
//! Effects of the scenario that act on the voltage source itself (`pwm_drive`: the
//! firmware's update rate and quantization) wrap every drive installed, so the closed loop
//! sees the same drive chain as an open-loop run; the effects acting through the model's
//! hooks (`supply_sag`, `moment_gain`, drag terms) belong to the simulator already.

use super::vehicle::Vehicle;
use crate::controller::Command;
use crate::error::ControlError;
use ipmc_model::effects::{wrap_source, Effect};
use ipmc_model::sim::Simulator;
use ipmc_model::{Sample, SineDrive, VoltageSource};
use std::sync::Arc;

/// A simulated vehicle driven by a controller.
#[derive(Debug)]
pub struct SimVehicle {
    sim: Simulator,
    limit_v: f64,
    source_effects: Vec<Arc<dyn Effect>>,
}

impl SimVehicle {
    /// Wraps a simulator; `limit_v` is the saturation of the fin voltage (5 V in ch 5).
    /// Every controller update jumps the voltage and rings the fin's top modes, so the
    /// simulator's error norm weighs them down from here on
    /// ([`Simulator::weigh_top_modes_for_closed_loop`]) unless its solver options set
    /// `top_mode_weight`.
    pub fn new(mut sim: Simulator, limit_v: f64) -> Self {
        sim.weigh_top_modes_for_closed_loop();
        SimVehicle {
            sim,
            limit_v,
            source_effects: Vec::new(),
        }
    }

    /// Like [`SimVehicle::new`], with every drive the controller installs wrapped by
    /// `effects` (through their `wrap_source` hook; effects without one leave the drive
    /// unchanged, so the scenario's whole list can be passed). The simulator's initial
    /// source should be wrapped the same way by the caller.
    pub fn with_effects(mut sim: Simulator, limit_v: f64, effects: Vec<Arc<dyn Effect>>) -> Self {
        sim.weigh_top_modes_for_closed_loop();
        SimVehicle {
            sim,
            limit_v,
            source_effects: effects,
        }
    }

    /// The drive before the controller's first command: no voltage (the 2 Hz of the
    /// ch 5 loops, saturated at `limit_v` like every drive installed later).
    pub fn rest_drive(limit_v: f64) -> Arc<dyn VoltageSource> {
        Arc::new(SineDrive {
            amplitude_v: 0.0,
            bias_v: 0.0,
            frequency_hz: 2.0,
            limit_v,
        })
    }

    /// The drive `V = B + A sin(2 pi f t)` of a command, through the source effects.
    pub fn drive(&self, c: &Command) -> Arc<dyn VoltageSource> {
        let sine: Arc<dyn VoltageSource> = Arc::new(SineDrive {
            amplitude_v: c.amplitude_v,
            bias_v: c.bias_v,
            frequency_hz: c.frequency_hz,
            limit_v: self.limit_v,
        });
        wrap_source(&self.source_effects, sine)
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
        let drive = self.drive(c);
        self.sim.set_input(drive);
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
