//! Voltage limits on the command: the fin must not be driven past what bends it safely
//! (5 V peak in ch 5, amplitude within +/-4 V and bias within +/-0.5 V in ch 6.3).
//!
//! The bias has priority over the amplitude under a peak-voltage limit `|B| + |A| <= V_max`:
//! the heading loop keeps its authority and the speed loop takes what is left, which is the
//! order in which the seed's fig 5.7 saturates the total voltage.
//!
//! [`LimitsConfig::apply_with_reserve`] is the allocation of the ch 5/7 laws: the bias keeps
//! its priority, but never takes the last `reserve` volts of the peak from an amplitude that
//! asks for them. The fin turns the vehicle only while it beats (the yaw a volt of bias buys
//! grows with the amplitude), so a bias that took the whole peak would leave a vehicle that
//! neither swims nor turns (docs/control.md, "Voltage allocation").

use crate::controller::types::Saturation;
use crate::error::{require_finite, require_non_negative, require_positive, ControlError};
use serde::{Deserialize, Serialize};

/// Limits applied to every command.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsConfig {
    /// Smallest amplitude, V. Default 0: a negative amplitude only shifts the fin's phase by
    /// half a period, it cannot reverse the thrust of the real vehicle.
    #[serde(default)]
    pub amplitude_min_v: f64,
    /// Largest amplitude, V. Default 5 (ch 5).
    #[serde(default = "five")]
    pub amplitude_max_v: f64,
    /// Largest bias magnitude, V. Default 5 (ch 5).
    #[serde(default = "five")]
    pub bias_max_abs_v: f64,
    /// Largest peak voltage `|B| + |A|`, V, or none. Default 5 (ch 5: "saturated between 5 V").
    #[serde(default = "some_five")]
    pub peak_max_v: Option<f64>,
}

fn five() -> f64 {
    5.0
}

fn some_five() -> Option<f64> {
    Some(5.0)
}

impl Default for LimitsConfig {
    fn default() -> Self {
        LimitsConfig {
            amplitude_min_v: 0.0,
            amplitude_max_v: 5.0,
            bias_max_abs_v: 5.0,
            peak_max_v: Some(5.0),
        }
    }
}

impl LimitsConfig {
    /// The limits of ch 6.3: amplitude within 4 V (and not negative), bias within 0.5 V.
    pub fn decoupling_default() -> Self {
        LimitsConfig {
            amplitude_min_v: 0.0,
            amplitude_max_v: 4.0,
            bias_max_abs_v: 0.5,
            peak_max_v: None,
        }
    }

    /// No limits at all (for linear-plant studies of the unconstrained designs).
    pub fn unlimited() -> Self {
        LimitsConfig {
            amplitude_min_v: f64::NEG_INFINITY,
            amplitude_max_v: f64::INFINITY,
            bias_max_abs_v: f64::INFINITY,
            peak_max_v: None,
        }
    }

    /// Checks the values; `field` is the path of this section.
    pub fn validate(&self, field: &str) -> Result<(), ControlError> {
        if self.amplitude_min_v.is_nan() {
            return Err(ControlError::invalid(
                format!("{field}.amplitude_min_v"),
                self.amplitude_min_v,
                "must be a number",
            ));
        }
        if self.amplitude_max_v.partial_cmp(&self.amplitude_min_v)
            != Some(std::cmp::Ordering::Greater)
        {
            return Err(ControlError::invalid(
                format!("{field}.amplitude_max_v"),
                self.amplitude_max_v,
                format!("must be above amplitude_min_v = {}", self.amplitude_min_v),
            ));
        }
        require_non_negative(&format!("{field}.bias_max_abs_v"), self.bias_max_abs_v).or_else(
            |e| {
                if self.bias_max_abs_v == f64::INFINITY {
                    Ok(())
                } else {
                    Err(e)
                }
            },
        )?;
        if let Some(p) = self.peak_max_v {
            require_positive(&format!("{field}.peak_max_v"), p)?;
            require_finite(&format!("{field}.peak_max_v"), p)?;
        }
        Ok(())
    }

    /// Clips a command; returns the applied amplitude and bias and which limits acted.
    pub fn apply(&self, amplitude_v: f64, bias_v: f64) -> (f64, f64, Saturation) {
        let mut sat = Saturation::default();
        let mut b_max = self.bias_max_abs_v;
        if let Some(p) = self.peak_max_v {
            b_max = b_max.min(p);
        }
        let b = clip(bias_v, -b_max, b_max, &mut sat.bias);
        let mut a_max = self.amplitude_max_v;
        let mut a_min = self.amplitude_min_v;
        if let Some(p) = self.peak_max_v {
            let room = (p - b.abs()).max(0.0);
            a_max = a_max.min(room);
            a_min = a_min.max(-room);
        }
        let a = clip(amplitude_v, a_min, a_max, &mut sat.amplitude);
        (a, b, sat)
    }

    /// Clips a command giving the amplitude priority under the peak limit: the speed keeps
    /// its share and the bias takes what is left (see [`VoltagePriority::Amplitude`]).
    pub fn apply_amplitude_first(&self, amplitude_v: f64, bias_v: f64) -> (f64, f64, Saturation) {
        let mut sat = Saturation::default();
        let mut a_max = self.amplitude_max_v;
        if let Some(p) = self.peak_max_v {
            a_max = a_max.min(p);
        }
        let a = clip(amplitude_v, self.amplitude_min_v, a_max, &mut sat.amplitude);
        let mut b_max = self.bias_max_abs_v;
        if let Some(p) = self.peak_max_v {
            b_max = b_max.min((p - a.abs()).max(0.0));
        }
        let b = clip(bias_v, -b_max, b_max, &mut sat.bias);
        (a, b, sat)
    }

    /// Clips a command with the bias first, as [`apply`](Self::apply), except that the bias
    /// leaves at least `min(reserve_v, requested amplitude)` of the peak to the amplitude.
    ///
    /// The reserve is taken only from what the amplitude asks for (clipped to its own
    /// limits), so a stop command (`A = 0`) still gets the whole peak for the bias. With
    /// `reserve_v = 0` this is exactly [`apply`](Self::apply). `Saturation::bias` is set when
    /// the bias was clipped, by its own limit or by the reserve: the heading integrator's
    /// anti-windup must see the bias actually allocated, not the one the law asked for.
    pub fn apply_with_reserve(
        &self,
        amplitude_v: f64,
        bias_v: f64,
        reserve_v: f64,
    ) -> (f64, f64, Saturation) {
        let Some(peak) = self.peak_max_v else {
            return self.apply(amplitude_v, bias_v);
        };
        let wanted = amplitude_v
            .max(self.amplitude_min_v)
            .min(self.amplitude_max_v)
            .min(peak);
        let kept = reserve_v.max(0.0).min(wanted.max(0.0));
        let narrowed = LimitsConfig {
            bias_max_abs_v: self.bias_max_abs_v.min(peak - kept),
            ..*self
        };
        narrowed.apply(amplitude_v, bias_v)
    }

    /// Clips a command with the given priority under the peak limit.
    pub fn apply_with(
        &self,
        priority: VoltagePriority,
        amplitude_v: f64,
        bias_v: f64,
    ) -> (f64, f64, Saturation) {
        match priority {
            VoltagePriority::Bias => self.apply(amplitude_v, bias_v),
            VoltagePriority::Amplitude => self.apply_amplitude_first(amplitude_v, bias_v),
        }
    }
}

/// `x` clipped to `[lo, hi]` (the upper bound checked first), setting `clipped` when it was.
fn clip(x: f64, lo: f64, hi: f64, clipped: &mut bool) -> f64 {
    if x > hi {
        *clipped = true;
        hi
    } else if x < lo {
        *clipped = true;
        lo
    } else {
        x
    }
}

/// Which channel keeps its voltage when `|B| + |A|` reaches the peak limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum VoltagePriority {
    /// The bias (heading) first, the amplitude takes what is left: the order of fig 5.7.
    #[default]
    Bias,
    /// The amplitude (speed) first. On the nonlinear vehicle the heading a volt of bias buys
    /// grows with the amplitude, so squeezing the amplitude to make room for more bias can
    /// lock the loop at the limit with the speed short (docs/control.md).
    Amplitude,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bias_keeps_priority_under_the_peak_limit() {
        let l = LimitsConfig::default();
        let (a, b, s) = l.apply(4.0, 2.0);
        assert_eq!((a, b), (3.0, 2.0));
        assert!(s.amplitude && !s.bias);
        let (a, b, s) = l.apply(1.0, -7.0);
        assert_eq!((a, b), (0.0, -5.0));
        assert!(s.amplitude && s.bias);
        let (a, _, s) = l.apply(-1.0, 0.0);
        assert_eq!(a, 0.0);
        assert!(s.amplitude);
        let d = LimitsConfig::decoupling_default();
        assert_eq!(d.apply(9.0, 0.7).0, 4.0);
        assert_eq!(d.apply(9.0, 0.7).1, 0.5);
        assert!(LimitsConfig {
            amplitude_max_v: -1.0,
            ..l
        }
        .validate("controller.limits")
        .unwrap_err()
        .to_string()
        .contains("controller.limits.amplitude_max_v"));
        assert!(LimitsConfig::unlimited().validate("x").is_ok());
    }

    #[test]
    fn the_reserve_keeps_the_fin_beating_under_a_saturated_bias() {
        let l = LimitsConfig::default();
        // The last corner of Table 7.1: the heading law asks for more than the peak while the
        // speed law asks for its cruise amplitude. Bias priority alone leaves A = 0.
        assert_eq!(l.apply(2.3, 6.0).0, 0.0);
        let (a, b, s) = l.apply_with_reserve(2.3, 6.0, 1.5);
        assert_eq!((a, b), (1.5, 3.5));
        assert!(s.amplitude && s.bias);
        // Reserve larger than the request: the amplitude keeps what it asked for.
        let (a, b, s) = l.apply_with_reserve(1.0, -6.0, 1.5);
        assert_eq!((a, b), (1.0, -4.0));
        assert!(!s.amplitude && s.bias);
        // A stop command leaves the whole peak to the bias.
        let (a, b, _) = l.apply_with_reserve(0.0, 6.0, 1.5);
        assert_eq!((a, b), (0.0, 5.0));
        // Inside the limits nothing changes; a zero reserve is the plain bias priority.
        assert_eq!(
            l.apply_with_reserve(2.0, 1.0, 1.5),
            (2.0, 1.0, Saturation::default())
        );
        for (a, b) in [(4.0, 2.0), (1.0, -7.0), (3.0, 4.5)] {
            assert_eq!(l.apply_with_reserve(a, b, 0.0), l.apply(a, b));
        }
        // Without a peak limit the channels are independent and the reserve has no role.
        let d = LimitsConfig::decoupling_default();
        assert_eq!(d.apply_with_reserve(3.0, 0.7, 1.5), d.apply(3.0, 0.7));
    }

    #[test]
    fn amplitude_priority_leaves_the_bias_what_is_left() {
        let l = LimitsConfig::default();
        let (a, b, s) = l.apply_with(VoltagePriority::Amplitude, 4.0, 2.0);
        assert_eq!((a, b), (4.0, 1.0));
        assert!(!s.amplitude && s.bias);
        let (a, b, s) = l.apply_with(VoltagePriority::Amplitude, 7.0, -1.0);
        assert_eq!((a, b), (5.0, 0.0));
        assert!(s.amplitude && s.bias);
        let (a, b, s) = l.apply_with(VoltagePriority::Amplitude, 2.0, -1.0);
        assert_eq!((a, b), (2.0, -1.0));
        assert!(!s.any());
        assert_eq!(
            l.apply_with(VoltagePriority::Bias, 4.0, 2.0),
            l.apply(4.0, 2.0)
        );
    }
}
