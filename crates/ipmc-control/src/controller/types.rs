//! The one interface every controller implements, so the same code runs against the linear
//! plant, the nonlinear simulator (`ipmc simulate`) and the real vehicle (`ipmc drive`):
//! once per sample it receives the reference and the measured speed and heading, and returns
//! the amplitude and bias of the fin voltage `V = B + A sin(2 pi f t)` (fig 6.1).
//!
//! Sign convention (eq 6.8): every tracking error is `e = reference - measurement`.

use crate::error::ControlError;

/// What the vehicle's sensors (camera, simulator) report at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Time of the sample, seconds.
    pub t_s: f64,
    /// Speed of the centre of mass `v_h` (eq 5.1), m/s.
    pub speed_mps: f64,
    /// Heading (yaw) angle `phi` (fig 5.1, 6.2), rad; may be wrapped to (-pi, pi], the
    /// controllers unwrap it.
    pub heading_rad: f64,
}

/// The commanded speed and heading at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// Commanded speed `v_ref`, m/s.
    pub speed_ref_mps: f64,
    /// Commanded heading `phi_ref`, rad (continuous, not wrapped).
    pub heading_ref_rad: f64,
}

/// Which limits were active on a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Saturation {
    /// The amplitude was clipped.
    pub amplitude: bool,
    /// The bias was clipped.
    pub bias: bool,
}

impl Saturation {
    /// True when any limit was active.
    pub fn any(self) -> bool {
        self.amplitude || self.bias
    }
}

/// The fin voltage parameters for the next sample period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Amplitude `A` of the sine, volts.
    pub amplitude_v: f64,
    /// Bias `B` (offset) of the voltage, volts.
    pub bias_v: f64,
    /// Frequency of the sine, Hz (fixed at 2 Hz near the fin's natural frequency in the seed).
    pub frequency_hz: f64,
    /// Which limits clipped this command.
    pub saturated: Saturation,
    /// True when the reference was outside the range the controller's feedforward is valid
    /// for and was clamped (eq 5.3 holds for 1.86e-3 <= v_ref <= 10.6e-3 m/s).
    pub reference_clamped: bool,
}

/// Internal signals a controller can expose for logging and plots.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Telemetry {
    /// Reference-model speed `v_m` (MRAC, eq 8.10), m/s.
    pub model_speed_mps: Option<f64>,
    /// Reference-model heading `phi_m` (MRAC, eq 8.10), rad.
    pub model_heading_rad: Option<f64>,
    /// Norm of the adaptive parameter vector `||Theta||` (fig 8.3).
    pub parameter_norm: Option<f64>,
    /// The steady-state amplitude feed-forward `A_ss(v_ref)` (eq 5.3), volts.
    pub feedforward_amplitude_v: Option<f64>,
}

/// A discrete-time speed and heading controller.
pub trait Controller: Send {
    /// Computes the command for the next sample period of `dt_s` seconds from the current
    /// reference and measurement. Fails on non-finite inputs or a non-positive step.
    fn step(
        &mut self,
        reference: &Reference,
        measurement: &Measurement,
        dt_s: f64,
    ) -> Result<Command, ControlError>;

    /// Returns the controller to its initial state (integrators, filters and adaptive
    /// parameters), as before the first sample.
    fn reset(&mut self);

    /// A short name for logs (`proportional`, `pi`, `decoupling`, `mrac`).
    fn name(&self) -> &'static str;

    /// Whether the controller should see the heading averaged over a drive period when the
    /// vehicle's heading wobbles with the stroke (the default of a closed loop's
    /// `heading_filter: auto`). The linear-model designs of ch 6 and 8 assume the averaged
    /// heading; the fast proportional yaw law of ch 5 is destabilized by the average's delay.
    fn prefers_averaged_heading(&self) -> bool {
        true
    }

    /// Internal signals of the last step.
    fn telemetry(&self) -> Telemetry {
        Telemetry::default()
    }
}

/// Checks the inputs every controller relies on.
pub fn check_inputs(
    reference: &Reference,
    measurement: &Measurement,
    dt_s: f64,
) -> Result<(), ControlError> {
    let checks = [
        ("reference.speed_ref_mps", reference.speed_ref_mps),
        ("reference.heading_ref_rad", reference.heading_ref_rad),
        ("measurement.speed_mps", measurement.speed_mps),
        ("measurement.heading_rad", measurement.heading_rad),
        ("measurement.t_s", measurement.t_s),
    ];
    for (name, v) in checks {
        if !v.is_finite() {
            return Err(ControlError::InvalidSignal {
                name: name.to_string(),
                reason: format!(
                    "{v} at t = {} s (the sensor or the simulation produced a non-finite value)",
                    measurement.t_s
                ),
            });
        }
    }
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(ControlError::InvalidSignal {
            name: "dt_s".into(),
            reason: format!("the sample period must be positive, got {dt_s}"),
        });
    }
    Ok(())
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(x: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut y = x.rem_euclid(two_pi);
    if y > std::f64::consts::PI {
        y -= two_pi;
    }
    y
}

/// Turns a heading that may jump by 2 pi (a camera's atan2) into a continuous one.
#[derive(Debug, Clone, Copy, Default)]
pub struct HeadingUnwrapper {
    last: Option<f64>,
}

impl HeadingUnwrapper {
    /// The continuous heading closest to the previous sample.
    pub fn unwrap(&mut self, heading_rad: f64) -> f64 {
        let out = match self.last {
            None => heading_rad,
            Some(prev) => prev + wrap_angle(heading_rad - prev),
        };
        self.last = Some(out);
        out
    }

    /// Forgets the history.
    pub fn reset(&mut self) {
        self.last = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn unwrapping_follows_a_turn_through_pi() {
        let mut u = HeadingUnwrapper::default();
        let mut out = Vec::new();
        for k in 0..40 {
            let truth = 0.2 * k as f64;
            out.push((truth, u.unwrap(wrap_angle(truth))));
        }
        for (truth, got) in out {
            assert!((truth - got).abs() < 1e-12);
        }
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
    }

    #[test]
    fn non_finite_measurements_are_refused() {
        let r = Reference::default();
        let m = Measurement {
            speed_mps: f64::NAN,
            ..Default::default()
        };
        let err = check_inputs(&r, &m, 0.01).unwrap_err().to_string();
        assert!(err.contains("measurement.speed_mps"), "{err}");
        assert!(check_inputs(&r, &Measurement::default(), 0.0).is_err());
    }
}
