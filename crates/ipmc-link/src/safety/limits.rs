//! Drive setpoints and the limits every setpoint is checked against before anything is sent.
//!
//! The defaults are the seed's: the IPMC voltage saturates at 5 V (ch 5.1.1, the bound the
//! protocol's encoding also enforces), the decoupling controller of ch 6.3 limits the amplitude
//! to 4 V and the bias to 0.5 V; the open-loop heading runs of Fig 6.6 use up to 1 V of bias,
//! which is this module's default bias limit.

use serde::{Deserialize, Serialize};

use crate::error::LinkError;
use crate::protocol::{Waveform, FULL_SCALE_V, MAX_FREQUENCY_HZ};

/// The biased sine the vehicle should apply: `bias_v + amplitude_v sin(2 pi frequency_hz t)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Setpoint {
    /// Sine amplitude in volts (>= 0).
    pub amplitude_v: f64,
    /// Bias (offset) in volts; its sign steers the vehicle (ch 5.1).
    pub bias_v: f64,
    /// Frequency in hertz; the seed drives at 2 Hz, near the fin's first bending mode.
    pub frequency_hz: f64,
}

impl Setpoint {
    /// 0 V (at the seed's 2 Hz, so a later amplitude change keeps the frequency).
    pub const OFF: Setpoint = Setpoint {
        amplitude_v: 0.0,
        bias_v: 0.0,
        frequency_hz: 2.0,
    };

    /// The largest voltage magnitude of the waveform, `|bias| + amplitude`.
    pub fn peak_v(&self) -> f64 {
        self.bias_v.abs() + self.amplitude_v
    }

    /// The protocol encoding of this setpoint.
    pub fn waveform(&self) -> Result<Waveform, LinkError> {
        Waveform::new(self.amplitude_v, self.bias_v, self.frequency_hz)
    }
}

/// Limits on setpoints, checked before a command is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriveLimits {
    /// Largest amplitude in volts. Default 4.0 (the ch 6.3 controller limit).
    pub max_amplitude_v: f64,
    /// Largest bias magnitude in volts. Default 1.0 (Fig 6.6's largest bias).
    pub max_abs_bias_v: f64,
    /// Largest `|bias| + amplitude` in volts. Default 5.0, which is also the most allowed
    /// (the IPMC saturation of ch 5.1.1).
    pub max_peak_v: f64,
    /// Lowest frequency in hertz. Default 0.0.
    pub min_frequency_hz: f64,
    /// Highest frequency in hertz. Default 10.0; at most 20.
    pub max_frequency_hz: f64,
}

impl Default for DriveLimits {
    fn default() -> Self {
        DriveLimits {
            max_amplitude_v: 4.0,
            max_abs_bias_v: 1.0,
            max_peak_v: FULL_SCALE_V,
            min_frequency_hz: 0.0,
            max_frequency_hz: 10.0,
        }
    }
}

impl DriveLimits {
    /// Checks the limits themselves.
    pub fn validate(&self) -> Result<(), LinkError> {
        let bad = |field: &'static str, value: f64, reason: &str| LinkError::Config {
            field,
            value: format!("{value}"),
            reason: reason.to_string(),
        };
        if !(self.max_peak_v > 0.0 && self.max_peak_v <= FULL_SCALE_V) {
            return Err(bad(
                "max_peak_v",
                self.max_peak_v,
                "must lie in (0, 5] V: 5 V is the IPMC saturation limit (seed ch 5.1.1)",
            ));
        }
        if !(self.max_amplitude_v >= 0.0 && self.max_amplitude_v <= FULL_SCALE_V) {
            return Err(bad(
                "max_amplitude_v",
                self.max_amplitude_v,
                "must lie in [0, 5] V",
            ));
        }
        if !(self.max_abs_bias_v >= 0.0 && self.max_abs_bias_v <= FULL_SCALE_V) {
            return Err(bad(
                "max_abs_bias_v",
                self.max_abs_bias_v,
                "must lie in [0, 5] V",
            ));
        }
        if !(self.min_frequency_hz >= 0.0 && self.min_frequency_hz <= self.max_frequency_hz) {
            return Err(bad(
                "min_frequency_hz",
                self.min_frequency_hz,
                "must be >= 0 and <= max_frequency_hz",
            ));
        }
        if self.max_frequency_hz.is_nan() || self.max_frequency_hz > MAX_FREQUENCY_HZ {
            return Err(bad(
                "max_frequency_hz",
                self.max_frequency_hz,
                "must be at most 20 Hz",
            ));
        }
        Ok(())
    }

    /// Whether `sp` is within the limits; the error names the violated limit.
    pub fn check(&self, sp: &Setpoint) -> Result<(), LinkError> {
        let finite =
            sp.amplitude_v.is_finite() && sp.bias_v.is_finite() && sp.frequency_hz.is_finite();
        if !finite {
            return Err(LinkError::LimitViolation {
                field: "setpoint",
                value: f64::NAN,
                limit: 0.0,
                unit: "",
                hint: "amplitude, bias and frequency must be finite numbers",
            });
        }
        if sp.amplitude_v < 0.0 {
            return Err(LinkError::LimitViolation {
                field: "amplitude_v",
                value: sp.amplitude_v,
                limit: 0.0,
                unit: "V",
                hint:
                    "the amplitude must not be negative; use a negative bias to turn the other way",
            });
        }
        if sp.amplitude_v > self.max_amplitude_v {
            return Err(LinkError::LimitViolation {
                field: "amplitude_v",
                value: sp.amplitude_v,
                limit: self.max_amplitude_v,
                unit: "V",
                hint: "lower the amplitude or raise --max-amplitude",
            });
        }
        if sp.bias_v.abs() > self.max_abs_bias_v {
            return Err(LinkError::LimitViolation {
                field: "bias_v",
                value: sp.bias_v,
                limit: self.max_abs_bias_v,
                unit: "V",
                hint: "lower the bias magnitude or raise --max-bias",
            });
        }
        if sp.peak_v() > self.max_peak_v + 1e-12 {
            return Err(LinkError::LimitViolation {
                field: "|bias_v| + amplitude_v",
                value: sp.peak_v(),
                limit: self.max_peak_v,
                unit: "V",
                hint: "the fin must never see more than this; lower amplitude or bias",
            });
        }
        if sp.frequency_hz < self.min_frequency_hz || sp.frequency_hz > self.max_frequency_hz {
            let limit = if sp.frequency_hz < self.min_frequency_hz {
                self.min_frequency_hz
            } else {
                self.max_frequency_hz
            };
            return Err(LinkError::LimitViolation {
                field: "frequency_hz",
                value: sp.frequency_hz,
                limit,
                unit: "Hz",
                hint: "IPMC fins are driven near their first bending mode (2 Hz in the seed)",
            });
        }
        Ok(())
    }

    /// The closest setpoint within the limits: amplitude and bias are saturated (bias first,
    /// so that steering keeps priority over speed, as in the seed's controllers), then the
    /// amplitude is reduced until the peak fits. Non-finite inputs give [`Setpoint::OFF`].
    pub fn clamp(&self, sp: Setpoint) -> Setpoint {
        if !(sp.amplitude_v.is_finite() && sp.bias_v.is_finite() && sp.frequency_hz.is_finite()) {
            return Setpoint::OFF;
        }
        let bias_v = sp.bias_v.clamp(-self.max_abs_bias_v, self.max_abs_bias_v);
        let bias_v = bias_v.clamp(-self.max_peak_v, self.max_peak_v);
        let amplitude_v = sp
            .amplitude_v
            .clamp(0.0, self.max_amplitude_v)
            .min((self.max_peak_v - bias_v.abs()).max(0.0));
        Setpoint {
            amplitude_v,
            bias_v,
            frequency_hz: sp
                .frequency_hz
                .clamp(self.min_frequency_hz, self.max_frequency_hz),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_defaults() {
        let l = DriveLimits::default();
        l.validate().unwrap();
        // Fig 6.6: 3 V amplitude with 1 V bias is allowed; the 6 V run of Fig 4.24 is not.
        l.check(&Setpoint {
            amplitude_v: 3.0,
            bias_v: 1.0,
            frequency_hz: 2.0,
        })
        .unwrap();
        let err = l
            .check(&Setpoint {
                amplitude_v: 6.0,
                bias_v: 0.0,
                frequency_hz: 2.0,
            })
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("amplitude_v = 6.000 V exceeds the limit 4.000 V"),
            "{err}"
        );
    }

    #[test]
    fn peak_limit_and_clamp() {
        let l = DriveLimits {
            max_amplitude_v: 5.0,
            ..DriveLimits::default()
        };
        let sp = Setpoint {
            amplitude_v: 4.5,
            bias_v: 0.8,
            frequency_hz: 2.0,
        };
        assert!(l.check(&sp).is_err());
        let c = l.clamp(sp);
        assert!((c.bias_v - 0.8).abs() < 1e-12);
        assert!((c.amplitude_v - 4.2).abs() < 1e-12);
        l.check(&c).unwrap();
        assert_eq!(
            l.clamp(Setpoint {
                amplitude_v: f64::NAN,
                ..sp
            }),
            Setpoint::OFF
        );
    }

    #[test]
    fn limits_above_the_rating_are_rejected() {
        let l = DriveLimits {
            max_peak_v: 6.0,
            ..DriveLimits::default()
        };
        assert!(l.validate().unwrap_err().to_string().contains("max_peak_v"));
    }
}
