//! The vehicle physics of `ipmc-model` (eq 4.16) driven by the emulated firmware.
//!
//! The firmware's output is handed to [`ipmc_model::Simulator`] as a voltage source. The 8-bit
//! amplitude quantisation of the PWM is kept (each level of the staircase is what the fin
//! sees), but the sample-and-hold in time is not: the simulator reads the quantised level of
//! the continuous sine, which spares the integrator a discontinuity every 2 ms. The hold
//! delays the drive by half a sample (1 ms, 0.7 degrees of phase at 2 Hz), negligible against
//! the fin's RC time constants.

use std::sync::Arc;

use anyhow::Context;
use ipmc_link::emulator::Firmware;
use ipmc_link::emulator::Pwm8;
use ipmc_model::solver::SolverOptions;
use ipmc_model::{ModelConfig, VoltageSource};

use super::{PhysicsState, VehiclePhysics};

/// The firmware's output as a voltage source (a frozen copy; replaced on every change).
#[derive(Debug, Clone)]
struct FirmwareSource {
    firmware: Firmware,
    pwm: Pwm8,
    start_s: f64,
}

impl VoltageSource for FirmwareSource {
    fn voltages(&self, t_s: f64, out: &mut [f64]) {
        let w = self.firmware.waveform();
        let v = if w.is_off() {
            0.0
        } else {
            // The firmware's phase at `t`, without the sample-and-hold (see the module doc).
            let target = self.firmware.ideal_output_v(t_s.max(self.start_s));
            self.pwm.level_v(self.pwm.duty(target))
        };
        out.iter_mut().for_each(|o| *o = v);
    }

    fn frequency_hz(&self) -> Option<f64> {
        Some(self.firmware.waveform().frequency_hz())
    }
}

/// The full model under the error-controlled integrator.
pub struct ModelPhysics {
    sim: ipmc_model::sim::Simulator,
    supply_v: f64,
    last: PhysicsState,
}

impl std::fmt::Debug for ModelPhysics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelPhysics")
            .field("t_s", &self.last.t_s)
            .finish()
    }
}

impl ModelPhysics {
    /// The vehicle of `model` at rest, driven by `firmware`.
    pub fn new(
        model: &ModelConfig,
        solver: &SolverOptions,
        firmware: &Firmware,
        supply_v: f64,
    ) -> anyhow::Result<Self> {
        let source = Arc::new(FirmwareSource {
            firmware: firmware.clone(),
            pwm: pwm(firmware, supply_v),
            start_s: 0.0,
        });
        let mut sim = ipmc_model::sim::Simulator::new(model, Vec::new(), solver, source)
            .context("building the vehicle model for the emulator")?;
        let s = sim.sample();
        Ok(ModelPhysics {
            sim,
            supply_v,
            last: PhysicsState {
                t_s: s.t_s,
                x_m: s.x_m,
                y_m: s.y_m,
                heading_rad: s.heading_rad,
                speed_mps: s.speed_mps,
                voltage_v: s.voltage_v,
            },
        })
    }
}

fn pwm(firmware: &Firmware, supply_v: f64) -> Pwm8 {
    Pwm8 {
        supply_v,
        sample_rate_hz: 0.0,
        max_output_v: firmware.config().max_output_v,
    }
}

impl VehiclePhysics for ModelPhysics {
    fn advance_to(&mut self, t_s: f64, _firmware: &Firmware) -> anyhow::Result<()> {
        if t_s <= self.sim.t_s() {
            return Ok(());
        }
        self.sim
            .advance_to(t_s)
            .with_context(|| format!("vehicle model at t = {:.3} s", self.sim.t_s()))?;
        let s = self.sim.sample();
        self.last = PhysicsState {
            t_s: s.t_s,
            x_m: s.x_m,
            y_m: s.y_m,
            heading_rad: s.heading_rad,
            speed_mps: s.speed_mps,
            voltage_v: s.voltage_v,
        };
        Ok(())
    }

    fn drive_changed(&mut self, firmware: &Firmware) {
        let start_s = self.sim.t_s();
        self.sim.set_input(Arc::new(FirmwareSource {
            firmware: firmware.clone(),
            pwm: pwm(firmware, self.supply_v),
            start_s,
        }));
    }

    fn state(&self) -> PhysicsState {
        self.last
    }

    fn name(&self) -> String {
        "ipmc-model vehicle (eq 4.16)".into()
    }
}
