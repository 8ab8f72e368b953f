//! The seed's identified linear plant as a stand-in for the vehicle physics.
//!
//! Used by `ipmc emulate --physics surrogate` (fast, deterministic, for tests and for machines
//! where the full model of `ipmc-model` cannot keep up with real time). The fin voltage the
//! firmware produces is demodulated over exactly one drive period (a boxcar that removes the
//! sine entirely): its mean is the bias `B`, `sqrt(2)` times its RMS about the mean is the
//! amplitude `A`. Then
//!
//! - speed: eq 6.2, `V(s)/A(s) = 0.0023827 / (0.005 s^2 + 5.03 s + 1)`. Its poles are at
//!   -0.1988 and -1006 1/s; the fast one (a millisecond) is below the demodulator's resolution,
//!   so the surrogate keeps the dominant first-order lag, gain 0.0023827 m/s/V and time constant
//!   1/0.19881 = 5.030 s;
//! - heading: eq 6.5, `phi(s)/B(s) = (0.1098 s + 0.03278) / (s^2 + 0.5738 s + 0.08212)`, in
//!   controllable canonical form;
//! - position: `x' = v cos(phi)`, `y' = v sin(phi)`.
//!
//! The bias-to-speed coupling of eq 6.3 has no steady-state effect (eq 6.4) and is left out.

use std::collections::VecDeque;

use ipmc_link::emulator::Firmware;

use super::{PhysicsState, VehiclePhysics};

/// Steady-state speed gain of eq 6.2, m/s per volt of amplitude.
pub const SPEED_GAIN_MPS_PER_V: f64 = 0.0023827;
/// The dominant time constant of eq 6.2, s.
pub const SPEED_TAU_S: f64 = 5.030;

/// Internal integration step, s.
const DT_S: f64 = 1e-3;

/// The first-order speed / second-order heading surrogate of eq 6.2 and 6.5.
#[derive(Debug, Clone)]
pub struct SeedLinearSurrogate {
    t_s: f64,
    speed_mps: f64,
    /// Heading filter state of eq 6.5 (controllable canonical form).
    z: [f64; 2],
    heading0_rad: f64,
    x_m: f64,
    y_m: f64,
    window: VecDeque<f64>,
    sum: f64,
    sum_sq: f64,
    last_voltage_v: f64,
}

impl SeedLinearSurrogate {
    /// At rest at the origin, heading `heading0_rad`.
    pub fn new(heading0_rad: f64) -> Self {
        SeedLinearSurrogate {
            t_s: 0.0,
            speed_mps: 0.0,
            z: [0.0; 2],
            heading0_rad,
            x_m: 0.0,
            y_m: 0.0,
            window: VecDeque::new(),
            sum: 0.0,
            sum_sq: 0.0,
            last_voltage_v: 0.0,
        }
    }

    fn heading_rad(&self) -> f64 {
        self.heading0_rad + 0.03278 * self.z[0] + 0.1098 * self.z[1]
    }

    /// The demodulated amplitude and bias over the last drive period.
    pub fn demodulated(&self) -> (f64, f64) {
        let n = self.window.len().max(1) as f64;
        let mean = self.sum / n;
        let var = (self.sum_sq / n - mean * mean).max(0.0);
        ((2.0 * var).sqrt(), mean)
    }
}

impl VehiclePhysics for SeedLinearSurrogate {
    fn advance_to(&mut self, t_s: f64, firmware: &Firmware) -> anyhow::Result<()> {
        let f = firmware.waveform().frequency_hz();
        // One full period of the drive (half a second for a bias without a sine).
        let period_samples = if f > 0.05 {
            (1.0 / (f * DT_S)).round() as usize
        } else {
            500
        };
        while self.t_s + DT_S <= t_s {
            self.t_s += DT_S;
            let v = firmware.output_v(self.t_s);
            self.last_voltage_v = v;
            self.window.push_back(v);
            self.sum += v;
            self.sum_sq += v * v;
            while self.window.len() > period_samples {
                if let Some(old) = self.window.pop_front() {
                    self.sum -= old;
                    self.sum_sq -= old * old;
                }
            }
            let (a, b) = self.demodulated();
            self.speed_mps += DT_S * (SPEED_GAIN_MPS_PER_V * a - self.speed_mps) / SPEED_TAU_S;
            let dz1 = -0.08212 * self.z[0] - 0.5738 * self.z[1] + b;
            self.z[0] += DT_S * self.z[1];
            self.z[1] += DT_S * dz1;
            let phi = self.heading_rad();
            self.x_m += DT_S * self.speed_mps * phi.cos();
            self.y_m += DT_S * self.speed_mps * phi.sin();
        }
        if !(self.speed_mps.is_finite() && self.x_m.is_finite() && self.heading_rad().is_finite()) {
            anyhow::bail!(
                "surrogate diverged at t = {:.3} s: speed {} m/s, heading {} rad",
                self.t_s,
                self.speed_mps,
                self.heading_rad()
            );
        }
        Ok(())
    }

    fn drive_changed(&mut self, _firmware: &Firmware) {}

    fn state(&self) -> PhysicsState {
        PhysicsState {
            t_s: self.t_s,
            x_m: self.x_m,
            y_m: self.y_m,
            heading_rad: self.heading_rad(),
            speed_mps: self.speed_mps,
            voltage_v: self.last_voltage_v,
        }
    }

    fn name(&self) -> String {
        "seed linear surrogate (eq 6.2 speed, eq 6.5 heading)".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ipmc_link::emulator::FirmwareConfig;
    use ipmc_link::Message;
    use ipmc_link::SetDrive;

    fn drive(fw: &mut Firmware, t: f64, a: f64, b: f64) {
        let p = Message::SetDrive(SetDrive::new(1, a, b, 2.0).unwrap()).to_bytes();
        fw.handle_payload(t, &p);
    }

    #[test]
    fn speed_follows_eq_6_2() {
        // 3.5 V at 2 Hz (Fig 6.3): steady state 0.0023827 * 3.5 = 8.34 mm/s, 63 % after tau.
        let cfg = FirmwareConfig {
            watchdog_s: 100.0,
            ..FirmwareConfig::default()
        };
        let mut fw = Firmware::new(cfg, 0.0).unwrap();
        drive(&mut fw, 0.0, 3.5, 0.0);
        let mut s = SeedLinearSurrogate::new(0.0);
        s.advance_to(SPEED_TAU_S, &fw).unwrap();
        let (a, b) = s.demodulated();
        // The 8-bit PWM staircase keeps the demodulated amplitude within a step of 3.5 V.
        assert!((a - 3.5).abs() < 0.03, "{a}");
        assert!(b.abs() < 0.03, "{b}");
        let v_ss = SPEED_GAIN_MPS_PER_V * 3.5;
        // One demodulator period (0.5 s) of lag: v(tau) ~ v_ss (1 - e^-(tau - 0.25)/tau).
        let expect = v_ss * (1.0 - (-(SPEED_TAU_S - 0.25) / SPEED_TAU_S).exp());
        assert!(
            (s.state().speed_mps - expect).abs() < 0.02 * v_ss,
            "{} {expect}",
            s.state().speed_mps
        );
        s.advance_to(40.0, &fw).unwrap();
        assert!((s.state().speed_mps - v_ss).abs() < 0.01 * v_ss);
        assert!(s.state().heading_rad.abs() < 0.01);
    }

    #[test]
    fn bias_turns_the_vehicle_as_eq_6_5() {
        let cfg = FirmwareConfig {
            watchdog_s: 1000.0,
            ..FirmwareConfig::default()
        };
        let mut fw = Firmware::new(cfg, 0.0).unwrap();
        drive(&mut fw, 0.0, 3.0, 0.5);
        let mut s = SeedLinearSurrogate::new(0.0);
        s.advance_to(120.0, &fw).unwrap();
        // Final value of eq 6.5 for a 0.5 V step: 0.5 * 0.03278 / 0.08212 = 0.1996 rad.
        assert!(
            (s.state().heading_rad - 0.1996).abs() < 0.005,
            "{}",
            s.state().heading_rad
        );
    }

    #[test]
    fn watchdog_stop_lets_the_vehicle_coast_down() {
        let mut fw = Firmware::new(FirmwareConfig::default(), 0.0).unwrap();
        drive(&mut fw, 0.0, 3.0, 0.0);
        let mut s = SeedLinearSurrogate::new(0.0);
        s.advance_to(0.9, &fw).unwrap();
        fw.poll(1.5);
        s.advance_to(20.0, &fw).unwrap();
        assert_eq!(s.demodulated().0, 0.0);
        assert!(s.state().speed_mps < 1e-4);
    }
}
