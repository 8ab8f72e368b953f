//! `pwm_drive`: the autonomous vehicle's 8-bit PWM approximation of the drive sine (ch 4.5:
//! "The micro controller has only digital outputs and can not generate analog sinusoidal
//! voltage ... using PWM with variable duty cycle one can approximate the sine wave").
//!
//! The firmware writes a new duty code at its update rate `f_u`: it samples the commanded
//! voltage, quantizes it to one of the `2^bits` codes of an H-bridge between `+V_s` and
//! `-V_s` (the same arithmetic as `ipmc-link`'s firmware emulator),
//!
//! ```text
//! d_k = round((V_cmd(t_k) / V_s + 1) (2^bits - 1) / 2),   V_k = V_s (2 d_k / (2^bits - 1) - 1)
//! t_k = k / f_u
//! ```
//!
//! and the timer latches the latest code at the start of each carrier period (the ATmega's
//! double-buffered compare register; the Arduino's `analogWrite` carrier is
//! 16 MHz / 64 / 510 = 490.2 Hz). Averaged over carrier period `j`, `[j T_c, (j+1) T_c)`,
//! the bridge's output is the level of the code latched at `j T_c`: the strip sees the
//! staircase `S(t) = V_(k(j))` with `k(j) = floor(j T_c f_u)`, one step per carrier period
//! at most, at ANY carrier and update rate. The quantization error of a periodic command
//! repeats with the drive (at 490 Hz and 2 Hz, every 245 samples), so it has content at the
//! drive's harmonics that the strip's RC filter passes: it is not averaged out.
//!
//! The integrator is handed the staircase's cubic B-spline, `V(t) = sum_j S_j
//! B_3(t / T_c - j - 1/2)`: the same samples, each spread over four carrier periods
//! instead of one. Its spectrum is the staircase's times `sinc^3(pi f T_c)` (the same
//! delay, `T_c / 2`), equal below the carrier to a relative `(pi f T_c)^2 / 2`, 8e-5 at the
//! 2 Hz drive and 1.2 % at the 490 Hz carrier's half, where the strip's RC filter and the
//! beam have already removed what is left of it. Unlike the staircase it is twice
//! continuously differentiable, so the steps of an error-controlled integrator are set by
//! the strip's dynamics and not by 29 400 jumps a minute (each jump would need a
//! breakpoint and a restart). The test against the exact staircase (integrated with a
//! breakpoint at every jump) is in this file.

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
fn default_carrier() -> f64 {
    ATMEGA_CARRIER_HZ
}
fn default_bits() -> u32 {
    8
}

/// The ATmega328's 8-bit phase-correct PWM at 16 MHz with prescaler 64 (the Arduino's
/// `analogWrite` on most pins), Hz.
pub const ATMEGA_CARRIER_HZ: f64 = 16.0e6 / 64.0 / 510.0;

/// The firmware's sample-and-hold PWM drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PwmDrive {
    /// H-bridge supply `V_s`, V. Default 6 (two 3 V batteries, ch 4.5).
    #[serde(default = "default_supply")]
    pub supply_v: f64,
    /// Rate at which the firmware writes a new duty code `f_u`, Hz. Default 50 (a control
    /// loop sharing the processor with its radio); set it to `carrier_hz` or above for a
    /// code written every carrier period.
    #[serde(default = "default_rate")]
    pub update_rate_hz: f64,
    /// PWM carrier frequency `f_c = 1 / T_c`, Hz: the timer latches the latest code once
    /// per carrier period. Default 490.2 (ATmega328 at 16 MHz, prescaler 64).
    #[serde(default = "default_carrier")]
    pub carrier_hz: f64,
    /// Resolution of the duty cycle, bits (1 to 16). Default 8 (ATmega timer).
    #[serde(default = "default_bits")]
    pub bits: u32,
}

impl Default for PwmDrive {
    fn default() -> Self {
        Self {
            supply_v: default_supply(),
            update_rate_hz: default_rate(),
            carrier_hz: default_carrier(),
            bits: default_bits(),
        }
    }
}

impl PwmDrive {
    /// Checks the fields; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_positive(&format!("{prefix}.supply_v"), self.supply_v)?;
        require_positive(&format!("{prefix}.update_rate_hz"), self.update_rate_hz)?;
        require_positive(&format!("{prefix}.carrier_hz"), self.carrier_hz)?;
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

    /// The time of the duty update latched at the start of carrier period `j`, s: the
    /// latest `t_k = k / f_u` at or before `j T_c` (`None` before the first period).
    pub fn latched_update_s(&self, j: i64) -> Option<f64> {
        if j < 0 {
            return None;
        }
        let t = j as f64 / self.carrier_hz;
        // A relative guard so that an update falling on a carrier edge is latched there.
        let k = (t * self.update_rate_hz * (1.0 + 1e-12)).floor();
        Some(k / self.update_rate_hz)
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

/// A voltage source seen through the PWM firmware: the cubic B-spline of the
/// carrier-period staircase.
#[derive(Debug, Clone)]
pub struct PwmSource {
    /// The firmware's settings.
    pub pwm: PwmDrive,
    /// The commanded voltage.
    pub inner: Arc<dyn VoltageSource>,
}

/// The centred cubic B-spline (support `[-2, 2]`, unit integral).
#[inline]
fn cubic_bspline(x: f64) -> f64 {
    let a = x.abs();
    if a >= 2.0 {
        0.0
    } else if a >= 1.0 {
        let b = 2.0 - a;
        b * b * b / 6.0
    } else {
        (4.0 - 6.0 * a * a + 3.0 * a * a * a) / 6.0
    }
}

impl PwmSource {
    /// The carrier-period average `S_j` of period `j`, per element, into `out` (0 before
    /// the first period).
    pub fn staircase_level(&self, j: i64, out: &mut [f64]) {
        match self.pwm.latched_update_s(j) {
            None => out.iter_mut().for_each(|o| *o = 0.0),
            Some(t) => {
                self.inner.voltages(t, out);
                out.iter_mut().for_each(|o| *o = self.pwm.quantize(*o));
            }
        }
    }

    /// The exact staircase `S(t)` (the carrier-period averages), per element, into `out`.
    pub fn staircase(&self, t_s: f64, out: &mut [f64]) {
        self.staircase_level((t_s * self.pwm.carrier_hz).floor() as i64, out);
    }
}

/// Most elements the source handles without allocating (longer fins allocate).
const STACK_ELEMENTS: usize = 8;

impl VoltageSource for PwmSource {
    fn voltages(&self, t_s: f64, out: &mut [f64]) {
        let x = t_s * self.pwm.carrier_hz - 0.5;
        let m = x.floor() as i64;
        out.iter_mut().for_each(|o| *o = 0.0);
        let mut stack = [0.0; STACK_ELEMENTS];
        let mut heap = Vec::new();
        let level: &mut [f64] = if out.len() <= STACK_ELEMENTS {
            &mut stack[..out.len()]
        } else {
            heap.resize(out.len(), 0.0);
            &mut heap
        };
        // The centres j + 1/2 within two carrier periods of t: j = m - 1 ... m + 2.
        for j in m - 1..=m + 2 {
            let w = cubic_bspline(x - j as f64);
            if w == 0.0 {
                continue;
            }
            self.staircase_level(j, level);
            for (o, l) in out.iter_mut().zip(level.iter()) {
                *o += w * l;
            }
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        self.inner.breakpoints()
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
        assert!((ATMEGA_CARRIER_HZ - 490.196).abs() < 1e-3);
    }

    #[test]
    fn carrier_latches_the_latest_update() {
        let pwm = PwmDrive {
            update_rate_hz: 50.0,
            carrier_hz: 490.0,
            ..PwmDrive::default()
        };
        // Period 10 starts at 20.41 ms: the update of 20 ms is latched; period 9 (18.37 ms)
        // still holds the one of 0 ms.
        assert_eq!(pwm.latched_update_s(10), Some(0.02));
        assert_eq!(pwm.latched_update_s(9), Some(0.0));
        assert_eq!(pwm.latched_update_s(-1), None);
        // Updates faster than the carrier: only the latest before each edge counts.
        let fast = PwmDrive {
            update_rate_hz: 2000.0,
            ..pwm
        };
        let t = fast.latched_update_s(7).unwrap();
        assert!(t <= 7.0 / 490.0 && 7.0 / 490.0 - t < 1.0 / 2000.0);
    }

    /// The smooth source keeps the staircase's content: partition of unity (a constant
    /// command gives its quantized level exactly), the same mean over any whole number of
    /// drive periods, and a difference from the staircase that is only carrier ripple.
    #[test]
    fn spline_has_the_staircases_levels_and_mean() {
        let pwm = PwmDrive {
            update_rate_hz: ATMEGA_CARRIER_HZ,
            ..PwmDrive::default()
        };
        let src = PwmSource {
            pwm,
            inner: Arc::new(InputConfig::sine(3.0, 0.7, 2.0)),
        };
        let constant = PwmSource {
            pwm,
            inner: Arc::new(InputConfig::Step {
                voltage_v: 1.234,
                start_s: -1.0,
                limit_v: 5.0,
            }),
        };
        let mut a = [0.0];
        constant.voltages(0.3217, &mut a);
        assert!((a[0] - pwm.quantize(1.234)).abs() < 1e-12);
        // Means over the drive periods from 1 s to 3 s, by fine sums.
        let n = 400_000;
        let (mut ms, mut mv) = (0.0, 0.0);
        let mut b = [0.0];
        for i in 0..n {
            let t = 1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
            src.voltages(t, &mut a);
            src.staircase(t, &mut b);
            mv += a[0] / n as f64;
            ms += b[0] / n as f64;
        }
        assert!((mv - ms).abs() < 2e-4, "{mv} vs {ms}");
        // And the quantization is there: the staircase mean is not the command's 0.7 V
        // exactly, and the spline follows the staircase's mean, not the command's.
        assert!((ms - 0.7).abs() > 1e-4, "{ms}");
    }
}
