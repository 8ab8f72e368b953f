//! `pwm_drive`: the autonomous vehicle's 8-bit PWM approximation of the drive sine (ch 4.5:
//! "The micro controller has only digital outputs and can not generate analog sinusoidal
//! voltage ... using PWM with variable duty cycle one can approximate the sine wave").
//!
//! The firmware samples the commanded voltage at its update rate `f_u`, quantizes it to
//! one of the `2^bits` duty codes of an H-bridge between `+V_s` and `-V_s`, and holds it
//! until the next update. Averaged over one PWM period (tens of kHz, far above the strip's
//! RC corner) the strip sees the staircase
//!
//! ```text
//! d_k = round((V_cmd(t_k) / V_s + 1) (2^bits - 1) / 2),   V_k = V_s (2 d_k / (2^bits - 1) - 1)
//! V(t) = V_k   for t_k <= t < t_{k+1},   t_k = k / f_u
//! ```
//!
//! (the same arithmetic as `ipmc-link`'s firmware emulator). A zero-order hold delays the
//! fundamental by `1 / (2 f_u)` and scales it by `sinc(pi f / f_u)`; at a slow update
//! rate (a firmware busy with its radio) the staircase is coarse and the fin's amplitude
//! drops.
//!
//! For the integrator each step of the staircase is a 2 %-of-a-period linear ramp (the
//! bridge's slew) between two breakpoints, so the voltage is continuous at every
//! breakpoint and no stage of a Rosenbrock step straddles a jump. Above
//! [`STAIRCASE_MAX_RATE_HZ`] the breakpoints would dominate the run time while the
//! staircase's effect shrinks to its delay: the source is then the commanded voltage
//! delayed by `1 / (2 f_u)` (the quantization's half-step error averages out in the
//! strip's RC filter).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::Effect;
use crate::error::{require_positive, ModelError};
use crate::input::VoltageSource;

fn default_supply() -> f64 {
    6.0
}
fn default_rate() -> f64 {
    50.0
}
fn default_bits() -> u32 {
    8
}

/// Above this update rate the staircase is replaced by its zero-order-hold delay.
pub const STAIRCASE_MAX_RATE_HZ: f64 = 100.0;

/// Width of each staircase ramp as a fraction of the update period.
const RAMP_FRACTION: f64 = 0.02;

/// The firmware's sample-and-hold PWM drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PwmDrive {
    /// H-bridge supply `V_s`, V. Default 6 (two 3 V batteries, ch 4.5).
    #[serde(default = "default_supply")]
    pub supply_v: f64,
    /// Duty-cycle update rate `f_u`, Hz. Default 50.
    #[serde(default = "default_rate")]
    pub update_rate_hz: f64,
    /// Resolution of the duty cycle, bits (1 to 16). Default 8 (ATmega timer).
    #[serde(default = "default_bits")]
    pub bits: u32,
    /// Last time at which the staircase declares breakpoints, s. Filled in from the run's
    /// duration when the effect is built; not part of a scenario.
    #[serde(skip)]
    pub horizon_s: f64,
}

impl Default for PwmDrive {
    fn default() -> Self {
        Self {
            supply_v: default_supply(),
            update_rate_hz: default_rate(),
            bits: default_bits(),
            horizon_s: 0.0,
        }
    }
}

impl PwmDrive {
    /// Checks the fields; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_positive(&format!("{prefix}.supply_v"), self.supply_v)?;
        require_positive(&format!("{prefix}.update_rate_hz"), self.update_rate_hz)?;
        if !(1..=16).contains(&self.bits) {
            return Err(ModelError::invalid(
                format!("{prefix}.bits"),
                self.bits as f64,
                "must be between 1 and 16",
            ));
        }
        Ok(())
    }

    /// The highest duty code `2^bits - 1`.
    fn top(&self) -> f64 {
        ((1u32 << self.bits) - 1) as f64
    }

    /// The averaged output of the duty code nearest `target_v`, V.
    pub fn quantize(&self, target_v: f64) -> f64 {
        let top = self.top();
        let v = target_v.clamp(-self.supply_v, self.supply_v);
        let d = ((v / self.supply_v + 1.0) * top / 2.0)
            .round()
            .clamp(0.0, top);
        self.supply_v * (2.0 * d / top - 1.0)
    }
}

impl Effect for PwmDrive {
    fn name(&self) -> &str {
        "pwm_drive"
    }

    fn wrap_source(&self, source: Arc<dyn VoltageSource>) -> Arc<dyn VoltageSource> {
        Arc::new(PwmSource {
            pwm: *self,
            inner: source,
        })
    }
}

/// A voltage source seen through the PWM firmware.
#[derive(Debug, Clone)]
pub struct PwmSource {
    /// The firmware's settings.
    pub pwm: PwmDrive,
    /// The commanded voltage.
    pub inner: Arc<dyn VoltageSource>,
}

impl PwmSource {
    fn staircase(&self) -> bool {
        self.pwm.update_rate_hz <= STAIRCASE_MAX_RATE_HZ
    }

    /// Quantized sample `k` (the level held from `t_k`), per element, into `out`.
    fn level(&self, k: i64, out: &mut [f64]) {
        if k < 0 {
            out.iter_mut().for_each(|o| *o = 0.0);
            return;
        }
        self.inner.voltages(k as f64 / self.pwm.update_rate_hz, out);
        out.iter_mut().for_each(|o| *o = self.pwm.quantize(*o));
    }
}

impl VoltageSource for PwmSource {
    fn voltages(&self, t_s: f64, out: &mut [f64]) {
        let fu = self.pwm.update_rate_hz;
        if !self.staircase() {
            let t = t_s - 0.5 / fu;
            if t < 0.0 {
                out.iter_mut().for_each(|o| *o = 0.0);
            } else {
                self.inner.voltages(t, out);
            }
            return;
        }
        if t_s < 0.0 {
            out.iter_mut().for_each(|o| *o = 0.0);
            return;
        }
        let k = (t_s * fu).floor() as i64;
        self.level(k, out);
        let into = t_s - k as f64 / fu;
        let ramp = RAMP_FRACTION / fu;
        if into < ramp {
            // Inside the ramp from the previous level: blend linearly.
            let f = into / ramp;
            let mut prev = vec![0.0; out.len()];
            self.level(k - 1, &mut prev);
            for (o, p) in out.iter_mut().zip(&prev) {
                *o = p + f * (*o - p);
            }
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        let mut b = self.inner.breakpoints();
        if self.staircase() && self.pwm.horizon_s > 0.0 {
            let fu = self.pwm.update_rate_hz;
            let ramp = RAMP_FRACTION / fu;
            let last = (self.pwm.horizon_s * fu).ceil() as i64;
            for k in 0..=last {
                let t = k as f64 / fu;
                if k > 0 {
                    b.push(t);
                }
                b.push(t + ramp);
            }
        }
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    fn frequency_hz(&self) -> Option<f64> {
        self.inner.frequency_hz()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::InputConfig;

    #[test]
    fn quantizes_like_the_firmware() {
        let p = PwmDrive {
            supply_v: 7.4,
            ..PwmDrive::default()
        };
        // 255 steps of 2 V_s / 255 = 58 mV; 0 V is not a level of an even code count.
        let step = 2.0 * 7.4 / 255.0;
        assert!((p.quantize(1.0) - 1.0).abs() <= 0.5 * step + 1e-12);
        assert!((p.quantize(0.0).abs() - 0.5 * step).abs() < 1e-12);
        assert_eq!(p.quantize(100.0), 7.4);
    }

    #[test]
    fn staircase_holds_samples_and_is_continuous_at_breakpoints() {
        let pwm = PwmDrive {
            supply_v: 6.0,
            update_rate_hz: 10.0,
            bits: 8,
            horizon_s: 2.0,
        };
        let src = pwm.wrap_source(Arc::new(InputConfig::sine(4.0, 0.0, 2.0)));
        let mut a = [0.0];
        let mut b = [0.0];
        // Mid-interval: the sample taken at t_k = 0.3 s, quantized.
        src.voltages(0.35, &mut a);
        let expect = pwm.quantize(4.0 * (std::f64::consts::TAU * 2.0 * 0.3).sin());
        assert!((a[0] - expect).abs() < 1e-12);
        src.voltages(0.39, &mut b);
        assert_eq!(a, b);
        // Every breakpoint is a point of continuity.
        let bps = src.breakpoints();
        assert!(bps.len() > 20);
        for &t in &bps {
            src.voltages(t - 1e-9, &mut a);
            src.voltages(t + 1e-9, &mut b);
            assert!((a[0] - b[0]).abs() < 1e-4, "jump at {t}: {} {}", a[0], b[0]);
        }
        // Above the staircase limit: the delayed command.
        let fast = PwmDrive {
            update_rate_hz: 500.0,
            ..pwm
        };
        let src = fast.wrap_source(Arc::new(InputConfig::sine(4.0, 0.0, 2.0)));
        src.voltages(0.101, &mut a);
        assert!((a[0] - 4.0 * (std::f64::consts::TAU * 2.0 * 0.1).sin()).abs() < 1e-12);
        assert!(src.breakpoints().is_empty());
    }
}
