//! The speed and yaw laws of ch 5 and their PI variant of ch 7:
//!
//! - speed (eq 5.2): `A = K_v e_v + A_ss(v_ref) [+ K_iv int e_v dt]`, `e_v = v_ref - v`;
//! - yaw (eq 5.4): `B = -K_phi e_phi [+ ...]`, written here as
//!   `B = sign (K_phi e_phi + K_iphi int e_phi dt)` with `e_phi = wrap(phi_ref - phi)`
//!   (see [`HeadingResponse`](super::HeadingResponse) for the sign);
//! - together (eq 5.5): `V = B + A sin(2 pi f t)`, saturated (5 V peak by default).
//!
//! Anti-windup is conditional integration: an integrator holds while its channel is clipped
//! and its error would drive it further into the limit.

use super::config::SpeedYawGains;
use crate::controller::{
    check_inputs, wrap_angle, Command, Controller, HeadingUnwrapper, Measurement, Reference,
    Telemetry,
};
use crate::error::ControlError;

/// The ch 5 / ch 7 controller.
#[derive(Debug, Clone)]
pub struct SpeedYawController {
    gains: SpeedYawGains,
    name: &'static str,
    integral_speed_v: f64,
    integral_heading_v: f64,
    unwrap: HeadingUnwrapper,
    last_feedforward_v: f64,
}

impl SpeedYawController {
    /// Builds from validated gains; `field` names the section in errors.
    pub fn new(
        gains: SpeedYawGains,
        name: &'static str,
        field: &str,
    ) -> Result<Self, ControlError> {
        gains.validate(field)?;
        Ok(SpeedYawController {
            gains,
            name,
            integral_speed_v: 0.0,
            integral_heading_v: 0.0,
            unwrap: HeadingUnwrapper::default(),
            last_feedforward_v: 0.0,
        })
    }

    /// The gains in use.
    pub fn gains(&self) -> &SpeedYawGains {
        &self.gains
    }
}

impl Controller for SpeedYawController {
    fn step(
        &mut self,
        reference: &Reference,
        measurement: &Measurement,
        dt_s: f64,
    ) -> Result<Command, ControlError> {
        check_inputs(reference, measurement, dt_s)?;
        let g = &self.gains;
        let heading = self.unwrap.unwrap(measurement.heading_rad);
        let e_v = reference.speed_ref_mps - measurement.speed_mps;
        let e_phi = wrap_angle(reference.heading_ref_rad - heading);
        let (a_ss, clamped) = g.steady.amplitude(reference.speed_ref_mps);
        self.last_feedforward_v = a_ss;
        let a_raw = g.kp_speed * e_v + a_ss + self.integral_speed_v;
        let b_raw = g.heading_sign * (g.kp_heading * e_phi + self.integral_heading_v);
        let (a, b, sat) = g.limits.apply(a_raw, b_raw);
        // Conditional integration: integrate unless clipped in the direction the error pushes.
        if g.ki_speed > 0.0 {
            let pushes_out = (a_raw > a && e_v > 0.0) || (a_raw < a && e_v < 0.0);
            if !pushes_out {
                self.integral_speed_v += g.ki_speed * e_v * dt_s;
            }
        }
        if g.ki_heading > 0.0 {
            let push = g.heading_sign * e_phi;
            let pushes_out = (b_raw > b && push > 0.0) || (b_raw < b && push < 0.0);
            if !pushes_out {
                self.integral_heading_v += g.ki_heading * e_phi * dt_s;
            }
        }
        Ok(Command {
            amplitude_v: a,
            bias_v: b,
            frequency_hz: g.frequency_hz,
            saturated: sat,
            reference_clamped: clamped,
        })
    }

    fn reset(&mut self) {
        self.integral_speed_v = 0.0;
        self.integral_heading_v = 0.0;
        self.unwrap.reset();
        self.last_feedforward_v = 0.0;
    }

    fn name(&self) -> &'static str {
        self.name
    }

    fn prefers_averaged_heading(&self) -> bool {
        // K_phi = 50 V/rad with the half-period delay of the average oscillates on the
        // nonlinear model; the yaw wobble of the head is small next to the heading steps.
        false
    }

    fn telemetry(&self) -> Telemetry {
        Telemetry {
            feedforward_amplitude_v: Some(self.last_feedforward_v),
            ..Default::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::config::{PiConfig, ProportionalConfig};
    use super::*;

    #[test]
    fn proportional_law_matches_eq_5_2_and_5_4() {
        let mut c = SpeedYawController::new(
            (&ProportionalConfig::default()).into(),
            "proportional",
            "controller",
        )
        .unwrap();
        let r = Reference {
            speed_ref_mps: 5e-3,
            heading_ref_rad: 0.05,
        };
        let m = Measurement {
            t_s: 0.0,
            speed_mps: 4e-3,
            heading_rad: 0.0,
        };
        let cmd = c.step(&r, &m, 0.05).unwrap();
        // A = 1100 * 1e-3 + 2.342975 = 3.442975 V; B = 50 * 0.05 = 2.5 V; peak 5 V clips A to 2.5 V.
        assert!((cmd.bias_v - 2.5).abs() < 1e-12);
        assert!((cmd.amplitude_v - 2.5).abs() < 1e-12 && cmd.saturated.amplitude);
        let r0 = Reference {
            speed_ref_mps: 5e-3,
            heading_ref_rad: 0.0,
        };
        let cmd = c.step(&r0, &m, 0.05).unwrap();
        assert!((cmd.amplitude_v - 3.442975).abs() < 1e-9 && !cmd.saturated.any());
        assert_eq!(cmd.frequency_hz, 2.0);
        let ff = c.telemetry().feedforward_amplitude_v.unwrap_or(f64::NAN);
        assert!((ff - 2.342975).abs() < 1e-9);
    }

    #[test]
    fn integrator_holds_while_clipped() {
        let mut c =
            SpeedYawController::new((&PiConfig::default()).into(), "pi", "controller").unwrap();
        let r = Reference {
            speed_ref_mps: 10e-3,
            heading_ref_rad: 0.0,
        };
        let m = Measurement {
            t_s: 0.0,
            speed_mps: 0.0,
            heading_rad: 0.0,
        };
        for _ in 0..100 {
            let cmd = c.step(&r, &m, 0.1).unwrap();
            assert!(cmd.saturated.amplitude);
        }
        assert_eq!(c.integral_speed_v, 0.0);
        c.reset();
        let cmd = c
            .step(
                &Reference {
                    speed_ref_mps: 5e-3,
                    heading_ref_rad: 0.0,
                },
                &Measurement {
                    speed_mps: 5e-3,
                    ..m
                },
                0.1,
            )
            .unwrap();
        assert!((cmd.amplitude_v - 2.342975).abs() < 1e-6);
    }
}
