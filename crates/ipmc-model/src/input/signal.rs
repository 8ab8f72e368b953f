//! The input signals a scenario can ask for, as one tagged enum (`kind: sine`, ...).
//!
//! The chirp of eq 3.22 is printed as `A sin(2 pi f(t) t)` with
//! `f(t) = f0 + (f1 - f0) t / T`; taken literally its instantaneous frequency sweeps from
//! `f0` to `2 f1 - f0`, not to the stated target `f1`. ipmc uses the linear chirp whose
//! instantaneous frequency is `f(t)`: phase `2 pi (f0 t + (f1 - f0) t^2 / (2 T))`
//! (docs/model.md, "eq 3.22").

use serde::{Deserialize, Serialize};

use crate::error::{require_non_negative, require_positive, ModelError};

/// One segment of a [`InputConfig::Schedule`]: from `t_s` on, drive a sine.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleSegment {
    /// Start of the segment, s.
    pub t_s: f64,
    /// Sine amplitude `A`, V. Default 0.
    #[serde(default)]
    pub amplitude_v: f64,
    /// Bias `B`, V. Default 0.
    #[serde(default)]
    pub bias_v: f64,
    /// Frequency, Hz. Default 2.
    #[serde(default = "default_frequency_hz")]
    pub frequency_hz: f64,
}

fn default_frequency_hz() -> f64 {
    2.0
}
fn default_amplitude_v() -> f64 {
    4.0
}
fn default_limit_v() -> f64 {
    5.0
}

/// A drive voltage signal applied to every element (or to one segment).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum InputConfig {
    /// `V = B + A sin(2 pi f (t - start))` after `start_s`, 0 before (eq 5.5).
    Sine {
        /// Amplitude `A`, V. Default 4.
        #[serde(default = "default_amplitude_v")]
        amplitude_v: f64,
        /// Bias `B`, V. Default 0.
        #[serde(default)]
        bias_v: f64,
        /// Frequency `f`, Hz. Default 2.
        #[serde(default = "default_frequency_hz")]
        frequency_hz: f64,
        /// Time the drive starts, s. Default 0.
        #[serde(default)]
        start_s: f64,
        /// Saturation limit, V: the voltage is clipped to +/- this. Default 5 (ch 5).
        #[serde(default = "default_limit_v")]
        limit_v: f64,
    },
    /// A constant voltage from `start_s` on (the 4 V step of ch 3.3 and 4.3.4).
    Step {
        /// Step height, V. Default 4.
        #[serde(default = "default_amplitude_v")]
        voltage_v: f64,
        /// Step time, s. Default 0.
        #[serde(default)]
        start_s: f64,
        /// Saturation limit, V. Default 5.
        #[serde(default = "default_limit_v")]
        limit_v: f64,
    },
    /// Linear chirp `A sin(2 pi (f0 t + (f1 - f0) t^2 / (2 T)))` (eq 3.22, resolved).
    Chirp {
        /// Amplitude `A`, V. Default 4.
        #[serde(default = "default_amplitude_v")]
        amplitude_v: f64,
        /// Initial frequency `f0`, Hz. Default 0.01 (Table 3.3).
        #[serde(default = "default_f0")]
        f0_hz: f64,
        /// Target frequency `f1`, Hz. Default 10 (Table 3.3).
        #[serde(default = "default_f1")]
        f1_hz: f64,
        /// Target time `T`, s. Default 1000 (Table 3.3).
        #[serde(default = "default_chirp_t")]
        sweep_s: f64,
        /// Saturation limit, V. Default 5.
        #[serde(default = "default_limit_v")]
        limit_v: f64,
    },
    /// Sines whose amplitude, bias and frequency change at given times (ch 6.1's steps).
    Schedule {
        /// Segments in increasing time; before the first, 0 V.
        segments: Vec<ScheduleSegment>,
        /// Saturation limit, V. Default 5.
        #[serde(default = "default_limit_v")]
        limit_v: f64,
    },
    /// A sampled voltage, linear between samples and held after the last one (read from a
    /// CSV by the command-line tool).
    Series {
        /// Sample times, s, strictly increasing.
        #[serde(default)]
        t_s: Vec<f64>,
        /// Voltages, V.
        #[serde(default)]
        voltage_v: Vec<f64>,
        /// A CSV file with columns `t_s, voltage_v` to read the samples from instead; the
        /// command-line tool loads it (relative to the scenario file) before the run.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        file: Option<String>,
        /// Saturation limit, V. Default 5.
        #[serde(default = "default_limit_v")]
        limit_v: f64,
    },
}

fn default_f0() -> f64 {
    0.01
}
fn default_f1() -> f64 {
    10.0
}
fn default_chirp_t() -> f64 {
    1000.0
}

impl Default for InputConfig {
    fn default() -> Self {
        InputConfig::Sine {
            amplitude_v: 4.0,
            bias_v: 0.0,
            frequency_hz: 2.0,
            start_s: 0.0,
            limit_v: 5.0,
        }
    }
}

impl InputConfig {
    /// The 2 Hz sine of eq 5.5 with amplitude and bias.
    pub fn sine(amplitude_v: f64, bias_v: f64, frequency_hz: f64) -> Self {
        InputConfig::Sine {
            amplitude_v,
            bias_v,
            frequency_hz,
            start_s: 0.0,
            limit_v: 5.0,
        }
    }

    /// A sine of `amplitude_v` at `frequency_hz` from `start_s`, whose bias steps from 0 to
    /// `bias_v` at `step_s` (the heading experiment of ch 6.1.3, eq 6.5: 3 V, 0.5 V from
    /// 10 s), limited to 5 V.
    pub fn bias_step(
        start_s: f64,
        step_s: f64,
        amplitude_v: f64,
        bias_v: f64,
        frequency_hz: f64,
    ) -> Self {
        let segment = |t_s, bias_v| ScheduleSegment {
            t_s,
            amplitude_v,
            bias_v,
            frequency_hz,
        };
        InputConfig::Schedule {
            segments: vec![segment(start_s, 0.0), segment(step_s, bias_v)],
            limit_v: 5.0,
        }
    }

    /// The saturation limit, V.
    pub fn limit_v(&self) -> f64 {
        match self {
            InputConfig::Sine { limit_v, .. }
            | InputConfig::Step { limit_v, .. }
            | InputConfig::Chirp { limit_v, .. }
            | InputConfig::Schedule { limit_v, .. }
            | InputConfig::Series { limit_v, .. } => *limit_v,
        }
    }

    /// The unsaturated voltage at `t_s`.
    pub fn raw(&self, t_s: f64) -> f64 {
        use std::f64::consts::TAU;
        match self {
            InputConfig::Sine {
                amplitude_v,
                bias_v,
                frequency_hz,
                start_s,
                ..
            } => {
                if t_s < *start_s {
                    0.0
                } else {
                    bias_v + amplitude_v * (TAU * frequency_hz * (t_s - start_s)).sin()
                }
            }
            InputConfig::Step {
                voltage_v, start_s, ..
            } => {
                if t_s < *start_s {
                    0.0
                } else {
                    *voltage_v
                }
            }
            InputConfig::Chirp {
                amplitude_v,
                f0_hz,
                f1_hz,
                sweep_s,
                ..
            } => {
                let phase = TAU * (f0_hz * t_s + (f1_hz - f0_hz) * t_s * t_s / (2.0 * sweep_s));
                amplitude_v * phase.sin()
            }
            InputConfig::Schedule { segments, .. } => {
                // Segments are validated to be sorted; the phase restarts at each segment's
                // start so that an amplitude step does not jump the phase.
                match segments.iter().rev().find(|s| s.t_s <= t_s) {
                    None => 0.0,
                    Some(s) => {
                        s.bias_v + s.amplitude_v * (TAU * s.frequency_hz * (t_s - s.t_s)).sin()
                    }
                }
            }
            InputConfig::Series {
                t_s: ts, voltage_v, ..
            } => {
                if ts.is_empty() {
                    return 0.0;
                }
                if t_s <= ts[0] {
                    return voltage_v[0];
                }
                let k = ts.partition_point(|&x| x <= t_s);
                if k >= ts.len() {
                    return voltage_v[ts.len() - 1];
                }
                let (t0, t1) = (ts[k - 1], ts[k]);
                let f = (t_s - t0) / (t1 - t0);
                voltage_v[k - 1] + f * (voltage_v[k] - voltage_v[k - 1])
            }
        }
    }

    /// The applied (saturated) voltage at `t_s`.
    #[inline]
    pub fn voltage(&self, t_s: f64) -> f64 {
        let l = self.limit_v();
        self.raw(t_s).clamp(-l, l)
    }

    /// Times at which the signal is discontinuous (the integrator restarts there).
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            InputConfig::Sine {
                start_s, bias_v, ..
            } if *start_s > 0.0 || *bias_v != 0.0 => vec![*start_s],
            InputConfig::Step { start_s, .. } => vec![*start_s],
            InputConfig::Schedule { segments, .. } => segments.iter().map(|s| s.t_s).collect(),
            _ => Vec::new(),
        }
    }

    /// Checks ranges; `prefix` is the field path for messages (e.g. `input`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_positive(&format!("{prefix}.limit_v"), self.limit_v())?;
        match self {
            InputConfig::Sine {
                amplitude_v,
                bias_v,
                frequency_hz,
                start_s,
                ..
            } => {
                finite(&format!("{prefix}.amplitude_v"), *amplitude_v)?;
                finite(&format!("{prefix}.bias_v"), *bias_v)?;
                require_positive(&format!("{prefix}.frequency_hz"), *frequency_hz)?;
                require_non_negative(&format!("{prefix}.start_s"), *start_s)?;
            }
            InputConfig::Step {
                voltage_v, start_s, ..
            } => {
                finite(&format!("{prefix}.voltage_v"), *voltage_v)?;
                require_non_negative(&format!("{prefix}.start_s"), *start_s)?;
            }
            InputConfig::Chirp {
                amplitude_v,
                f0_hz,
                f1_hz,
                sweep_s,
                ..
            } => {
                finite(&format!("{prefix}.amplitude_v"), *amplitude_v)?;
                require_non_negative(&format!("{prefix}.f0_hz"), *f0_hz)?;
                require_positive(&format!("{prefix}.f1_hz"), *f1_hz)?;
                require_positive(&format!("{prefix}.sweep_s"), *sweep_s)?;
            }
            InputConfig::Schedule { segments, .. } => {
                if segments.is_empty() {
                    return Err(ModelError::invalid(
                        format!("{prefix}.segments"),
                        0.0,
                        "needs at least one segment",
                    ));
                }
                for (k, s) in segments.iter().enumerate() {
                    let p = format!("{prefix}.segments[{k}]");
                    require_non_negative(&format!("{p}.t_s"), s.t_s)?;
                    finite(&format!("{p}.amplitude_v"), s.amplitude_v)?;
                    finite(&format!("{p}.bias_v"), s.bias_v)?;
                    require_positive(&format!("{p}.frequency_hz"), s.frequency_hz)?;
                    if k > 0 && s.t_s <= segments[k - 1].t_s {
                        return Err(ModelError::invalid(
                            format!("{p}.t_s"),
                            s.t_s,
                            "segments must start at strictly increasing times",
                        ));
                    }
                }
            }
            InputConfig::Series {
                t_s,
                voltage_v,
                file,
                ..
            } => {
                if let (Some(f), true) = (file, t_s.is_empty()) {
                    return Err(ModelError::InvalidInput(format!(
                        "{prefix}.file `{f}` has not been loaded (load it into t_s and voltage_v first)"
                    )));
                }
                if t_s.is_empty() || t_s.len() != voltage_v.len() {
                    return Err(ModelError::invalid(
                        format!("{prefix}.t_s"),
                        t_s.len() as f64,
                        format!(
                            "needs as many times as voltages and at least one ({} times, {} voltages)",
                            t_s.len(),
                            voltage_v.len()
                        ),
                    ));
                }
                for k in 0..t_s.len() {
                    finite(&format!("{prefix}.t_s[{k}]"), t_s[k])?;
                    finite(&format!("{prefix}.voltage_v[{k}]"), voltage_v[k])?;
                    if k > 0 && t_s[k] <= t_s[k - 1] {
                        return Err(ModelError::invalid(
                            format!("{prefix}.t_s[{k}]"),
                            t_s[k],
                            "times must increase strictly",
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

fn finite(field: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ModelError::invalid(field, v, "must be a finite number"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_with_bias_saturates() {
        let s = InputConfig::sine(4.0, 2.0, 2.0);
        // Peak B + A = 6 V clipped to 5 V at t = 1/8 s.
        assert!((s.voltage(0.125) - 5.0).abs() < 1e-12);
        assert!((s.raw(0.125) - 6.0).abs() < 1e-12);
        assert!((s.voltage(0.375) + 2.0).abs() < 1e-12);
    }

    #[test]
    fn chirp_instantaneous_frequency_reaches_f1() {
        let c = InputConfig::Chirp {
            amplitude_v: 1.0,
            f0_hz: 0.0,
            f1_hz: 10.0,
            sweep_s: 10.0,
            limit_v: 5.0,
        };
        // Count zero crossings in the last second: f(t) in [9, 10] Hz -> about 19 crossings.
        let mut crossings = 0;
        let mut prev = c.voltage(9.0);
        for k in 1..=100_000 {
            let t = 9.0 + k as f64 * 1e-5;
            let v = c.voltage(t);
            if v.signum() != prev.signum() {
                crossings += 1;
            }
            prev = v;
        }
        assert!((18..=20).contains(&crossings), "{crossings}");
    }

    #[test]
    fn schedule_and_series() {
        let s = InputConfig::bias_step(0.0, 10.0, 3.0, 0.5, 2.0);
        assert!((s.voltage(10.0) - 0.5).abs() < 1e-12);
        assert_eq!(s.breakpoints(), vec![0.0, 10.0]);
        let r = InputConfig::Series {
            t_s: vec![0.0, 1.0, 2.0],
            voltage_v: vec![0.0, 2.0, 1.0],
            file: None,
            limit_v: 5.0,
        };
        assert!((r.voltage(0.5) - 1.0).abs() < 1e-12);
        assert!((r.voltage(1.5) - 1.5).abs() < 1e-12);
        assert!((r.voltage(9.0) - 1.0).abs() < 1e-12);
        assert!(r.validate("input").is_ok());
        let bad = InputConfig::Series {
            t_s: vec![0.0, 0.0],
            voltage_v: vec![0.0, 2.0],
            file: None,
            limit_v: 5.0,
        };
        assert!(bad
            .validate("input")
            .unwrap_err()
            .to_string()
            .contains("input.t_s[1]"));
    }
}
