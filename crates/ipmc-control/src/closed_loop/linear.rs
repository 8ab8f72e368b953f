//! Closed loops on a linear plant `G(s)` (eq 6.6/8.1): the controller samples the plant's
//! output every `dt_s`, and the plant advances exactly under the held command.

use super::record::{ClosedLoopRecord, LoopSample};
use crate::controller::{Controller, Measurement};
use crate::error::{require_positive, ControlError};
use crate::lti::LtiSim;
use crate::plant::LinearPlant;
use crate::reference::ReferenceSchedule;

/// Timing of a linear closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearRunOptions {
    /// Controller sample period, s.
    pub dt_s: f64,
    /// Length of the run, s.
    pub duration_s: f64,
}

/// Runs `controller` against `plant` from rest.
pub fn run_linear(
    plant: &LinearPlant,
    controller: &mut dyn Controller,
    reference: &ReferenceSchedule,
    opts: LinearRunOptions,
) -> Result<ClosedLoopRecord, ControlError> {
    require_positive("dt_s", opts.dt_s)?;
    require_positive("duration_s", opts.duration_s)?;
    let mut sim = LtiSim::new(plant.state_space()?);
    let steps = (opts.duration_s / opts.dt_s).round() as usize;
    let mut y = sim.output();
    let mut samples = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t_s = k as f64 * opts.dt_s;
        let measurement = Measurement {
            t_s,
            speed_mps: y[0],
            heading_rad: y[1],
        };
        let r = reference.at(t_s);
        let command = controller.step(&r, &measurement, opts.dt_s)?;
        samples.push(LoopSample {
            t_s,
            reference: r,
            measurement,
            command,
            telemetry: controller.telemetry(),
        });
        if k == steps {
            break;
        }
        y = sim.advance(&[command.amplitude_v, command.bias_v], opts.dt_s)?;
        // A speed beyond 10 m/s or a heading beyond 1000 rad is not a vehicle any more.
        if !(y[0].abs() < 10.0 && y[1].abs() < 1e3) {
            return Err(ControlError::Diverged {
                t_s: t_s + opts.dt_s,
                state: format!(
                    "speed {:.4e} m/s, heading {:.4e} rad, last command A = {:.3} V, B = {:.3} V",
                    y[0], y[1], command.amplitude_v, command.bias_v
                ),
            });
        }
    }
    Ok(ClosedLoopRecord {
        controller: controller.name().to_string(),
        samples,
    })
}
