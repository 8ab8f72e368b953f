//! The speed and yaw laws of ch 5 and their PI variant of ch 7:
//!
//! - speed (eq 5.2): `A = K_v e_v + A_ss(v_ref) [+ K_iv int e_v dt]`, `e_v = v_ref - v`;
//! - yaw (eq 5.4): `B = -K_phi e_phi [+ ...]`, written here as
//!   `B = sign (K_phi e_phi + K_iphi int e_phi dt)` with `e_phi = wrap(phi_ref - phi)`
//!   (see [`HeadingResponse`](super::HeadingResponse) for the sign);
//! - together (eq 5.5): `V = B + A sin(2 pi f t)`, saturated (5 V peak by default), the
//!   bias first but leaving the amplitude its reserve
//!   ([`LimitsConfig::apply_with_reserve`](crate::controller::LimitsConfig::apply_with_reserve)).
//!
//! Anti-windup works on the voltages actually allocated, not on the ones the laws asked
//! for: an integrator holds while its channel is clipped and its error would drive it
//! further into the limit (conditional integration), and with `anti_windup_time_s` the
//! heading integral is also pulled back toward the value at which the law's output equals
//! the allocated bias (back-calculation, `dI/dt = K_iphi e + (B_alloc - B_req) / T_t`, only
//! down to zero). Under the reserve the bias is clipped below the 5 V peak, so the heading
//! integrator stops winding up there too.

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
        let (a, b, sat) = g
            .limits
            .apply_with_reserve(a_raw, b_raw, g.amplitude_reserve_v);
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
            if let Some(t) = g.anti_windup_time_s {
                // Back-calculation in the law's own frame (before `heading_sign`): the excess
                // of the requested over the allocated bias bleeds out of the integrator at
                // the rate excess / T_t, but only the part the integrator put there. The
                // proportional term alone over the limit is not windup, and driving the
                // integral past zero would turn the vehicle the other way once the error falls.
                let excess = g.heading_sign * (b_raw - b);
                let i = self.integral_heading_v;
                if i * excess > 0.0 {
                    let step = excess * (dt_s / t).min(1.0);
                    self.integral_heading_v = if step.abs() >= i.abs() { 0.0 } else { i - step };
                }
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
    fn heading_integrator_unwinds_against_the_allocated_bias() {
        let cfg = PiConfig::default();
        let r = Reference {
            speed_ref_mps: 4.8e-3,
            heading_ref_rad: 0.05,
        };
        let m = Measurement {
            t_s: 0.0,
            speed_mps: 4.8e-3,
            heading_rad: 0.0,
        };
        let run = |gains: SpeedYawGains| {
            let mut c = SpeedYawController::new(gains, "pi", "controller").unwrap();
            // A heading integral wound up to 4 V by a long turn (the last corner of Table
            // 7.1), and a heading error of 0.05 rad: K_phi e + I = 6.5 V asks for more than
            // the peak, while the speed law asks for its cruise amplitude A_ss = 2.27 V.
            c.integral_heading_v = 4.0;
            for _ in 0..200 {
                let cmd = c.step(&r, &m, 0.05).unwrap();
                // The fin keeps its 1 V reserve, the bias gets the remaining 4 V.
                assert!((cmd.bias_v - 4.0).abs() < 1e-12, "{}", cmd.bias_v);
                assert!((cmd.amplitude_v - 1.0).abs() < 1e-12, "{}", cmd.amplitude_v);
                assert!(cmd.saturated.bias && cmd.saturated.amplitude);
            }
            c
        };
        // Back-calculation (T_t = 1 s, 10 s of saturation): the integral settles where the
        // law's output equals the allocated bias, 4 - 2.5 = 1.5 V (within 2.5 V * 0.95^200).
        let mut c = run((&cfg).into());
        assert!(
            (c.integral_heading_v - 1.5).abs() < 2.5 * 0.95f64.powi(200) + 1e-12,
            "{}",
            c.integral_heading_v
        );
        // So the law leaves the limit as soon as the error falls: at 0.04 rad, 2 V + 1.5 V.
        let smaller = Reference {
            heading_ref_rad: 0.04,
            ..r
        };
        let cmd = c.step(&smaller, &m, 0.05).unwrap();
        assert!(
            !cmd.saturated.bias && (cmd.bias_v - 3.5).abs() < 1e-3,
            "{cmd:?}"
        );
        // Conditional integration alone only freezes the wound-up 4 V: still at the limit.
        let mut gains: SpeedYawGains = (&cfg).into();
        gains.anti_windup_time_s = None;
        let mut c = run(gains);
        assert_eq!(c.integral_heading_v, 4.0);
        assert!(c.step(&smaller, &m, 0.05).unwrap().saturated.bias);
        // A proportional term alone over the limit leaves a zero integral at zero: nothing
        // was wound up, and a reversed integral would turn the vehicle back after the turn.
        let mut c = SpeedYawController::new((&cfg).into(), "pi", "controller").unwrap();
        for _ in 0..20 {
            let cmd = c
                .step(
                    &Reference {
                        heading_ref_rad: 0.2,
                        ..r
                    },
                    &m,
                    0.05,
                )
                .unwrap();
            assert!(cmd.saturated.bias);
        }
        assert_eq!(c.integral_heading_v, 0.0);
    }

    #[test]
    fn reserve_and_tracking_time_are_validated() {
        let bad = PiConfig {
            amplitude_reserve_v: 5.0,
            ..PiConfig::default()
        };
        let err = SpeedYawController::new((&bad).into(), "pi", "controller")
            .unwrap_err()
            .to_string();
        assert!(err.contains("controller.amplitude_reserve_v"), "{err}");
        let bad = PiConfig {
            anti_windup_time_s: Some(0.0),
            ..PiConfig::default()
        };
        let err = SpeedYawController::new((&bad).into(), "pi", "controller")
            .unwrap_err()
            .to_string();
        assert!(err.contains("controller.anti_windup_time_s"), "{err}");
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
