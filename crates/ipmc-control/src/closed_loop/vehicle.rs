//! What a closed loop needs from a vehicle, real or simulated: apply a command, advance in
//! time while reporting samples on a fixed grid, and read speed and heading off a sample.
//!
//! The nonlinear simulator of `ipmc-model` implements it (see `sim_vehicle`), and so does
//! [`LinearVehicle`], a linear plant with an optional stroke ripple on the speed, which tests
//! the closed loop and its measurement filter without the cost of the nonlinear model.

use crate::controller::Command;
use crate::error::ControlError;
use crate::lti::LtiSim;
use crate::plant::LinearPlant;

/// A vehicle a controller can drive.
pub trait Vehicle {
    /// One observation (the simulator's full sample, or speed and heading).
    type Sample;

    /// The current time, s.
    fn t_s(&self) -> f64;

    /// Applies the fin voltage parameters from now on.
    fn apply(&mut self, command: &Command) -> Result<(), ControlError>;

    /// Advances to `t_end_s`, calling `on_sample` at every multiple of `1/rate_hz` in
    /// `(t_now, t_end]` (and at `t = 0` on the first call).
    fn advance(
        &mut self,
        t_end_s: f64,
        rate_hz: f64,
        on_sample: &mut dyn FnMut(&Self::Sample),
    ) -> Result<(), ControlError>;

    /// Time (s), speed (m/s) and heading (rad) of a sample.
    fn observe(sample: &Self::Sample) -> (f64, f64, f64);
}

/// A sample of [`LinearVehicle`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSample {
    /// Time, s.
    pub t_s: f64,
    /// Speed, m/s (with the ripple).
    pub speed_mps: f64,
    /// Heading, rad.
    pub heading_rad: f64,
}

/// A linear plant `G(s)` as a vehicle, with an optional speed ripple
/// `ripple_mps_per_v * A * sin(4 pi f t)` (the thrust pulses twice per stroke).
#[derive(Debug, Clone)]
pub struct LinearVehicle {
    sim: LtiSim,
    u: [f64; 2],
    amplitude_v: f64,
    frequency_hz: f64,
    ripple_mps_per_v: f64,
    started: bool,
}

impl LinearVehicle {
    /// The plant at rest; `ripple_mps_per_v = 0` gives the plain linear plant.
    pub fn new(plant: &LinearPlant, ripple_mps_per_v: f64) -> Result<Self, ControlError> {
        Ok(LinearVehicle {
            sim: LtiSim::new(plant.state_space()?),
            u: [0.0; 2],
            amplitude_v: 0.0,
            frequency_hz: 2.0,
            ripple_mps_per_v,
            started: false,
        })
    }

    fn sample_now(&self) -> LinearSample {
        let y = self.sim.output();
        let t = self.sim.t_s();
        let ripple = self.ripple_mps_per_v
            * self.amplitude_v
            * (2.0 * std::f64::consts::TAU * self.frequency_hz * t).sin();
        LinearSample {
            t_s: t,
            speed_mps: y[0] + ripple,
            heading_rad: y[1],
        }
    }
}

impl Vehicle for LinearVehicle {
    type Sample = LinearSample;

    fn t_s(&self) -> f64 {
        self.sim.t_s()
    }

    fn apply(&mut self, command: &Command) -> Result<(), ControlError> {
        self.u = [command.amplitude_v, command.bias_v];
        self.amplitude_v = command.amplitude_v;
        self.frequency_hz = command.frequency_hz;
        Ok(())
    }

    fn advance(
        &mut self,
        t_end_s: f64,
        rate_hz: f64,
        on_sample: &mut dyn FnMut(&LinearSample),
    ) -> Result<(), ControlError> {
        let dt = 1.0 / rate_hz;
        if !self.started {
            self.started = true;
            on_sample(&self.sample_now());
        }
        while self.sim.t_s() < t_end_s - 1e-12 {
            let k = (self.sim.t_s() / dt + 1e-9).floor() + 1.0;
            let t_next = (k * dt).min(t_end_s);
            let h = t_next - self.sim.t_s();
            self.sim.advance(&self.u, h)?;
            if (t_next / dt - (t_next / dt).round()).abs() < 1e-6 {
                on_sample(&self.sample_now());
            }
        }
        Ok(())
    }

    fn observe(s: &LinearSample) -> (f64, f64, f64) {
        (s.t_s, s.speed_mps, s.heading_rad)
    }
}
