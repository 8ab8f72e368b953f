//! How long the closed loop can hold a course offset from the bias-free heading
//! (`vehicle.turn_limits.hold`, filled in by `ipmc plan` from `ipmc envelope`).
//!
//! A bias step buys the course its lead within a second or two (the envelope's frontier,
//! [`super::TurnLimits::lead_at`]), but a planned heading is followed by a heading loop
//! that adds its own corrections (line of sight: `atan(e / Delta)` for a cross-track
//! error `e`). When plan and correction together ask for more than the bias the speed
//! leaves, the loop drives the bias to its limit, the controller's allocation cuts the
//! amplitude down to its reserve, and at that amplitude the course establishes only the
//! lead of the bias-limit amplitude's established turns: on the tethered vehicle the head
//! then turns but the course does not follow, and the vehicle crawls (docs/planning.md,
//! obstacles-100). So the offset that can be held for any length of time is
//!
//!   steady = the largest established course lead at the amplitude left at the bias
//!            limit (the controller's amplitude reserve),
//!
//! and more, up to the frontier's lead at the planned speed, only for a while: the
//! allowance above `steady` decays as `exp(-t / settle_s)` with the time `t` the offset
//! has been above it, `settle_s` the time the course takes to settle into a held bias
//! (the envelope's slip time, steady sideslip over steady yaw rate). The planner checks
//! `|offset| <= steady + (lead(v) - steady) exp(-t_above / settle_s)`.

use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// `vehicle.turn_limits.hold`: the envelope's numbers for a held course offset.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HoldConfig {
    /// Course offset from the bias-free heading held for any length of time, rad: the
    /// largest established course lead at `amplitude_v`.
    pub steady_rad: f64,
    /// Amplitude left at the bias limit, V (the controller's amplitude reserve, at
    /// least the envelope's smallest amplitude): where `steady_rad` was read.
    pub amplitude_v: f64,
    /// Time constant of the allowance above `steady_rad`, s (the envelope's largest
    /// steady sideslip over steady yaw rate of the established turns at cruise).
    pub settle_s: f64,
}

/// The validated hold rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// Offset held for any length of time, rad.
    pub steady_rad: f64,
    /// Amplitude it was read at, V.
    pub amplitude_v: f64,
    /// Time constant of the allowance above it, s.
    pub settle_s: f64,
}

impl HoldConfig {
    /// Checks the numbers.
    pub fn validate(&self) -> Result<Hold, PlanError> {
        let ok = [self.steady_rad, self.amplitude_v, self.settle_s]
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
            && self.settle_s > 0.0;
        if !ok {
            return Err(PlanError::config(
                "vehicle.turn_limits.hold",
                format!("{self:?} has a negative or non-finite entry, or settle_s <= 0"),
                "give steady_rad >= 0, amplitude_v >= 0 and settle_s > 0 (ipmc plan fills them from ipmc envelope)",
            ));
        }
        Ok(Hold {
            steady_rad: self.steady_rad,
            amplitude_v: self.amplitude_v,
            settle_s: self.settle_s,
        })
    }
}

impl Hold {
    /// The largest offset allowed after `t_above_s` above the steady limit, when a bias
    /// step at this speed buys `lead_rad` (rad).
    pub fn allowed_rad(&self, lead_rad: f64, t_above_s: f64) -> f64 {
        if lead_rad <= self.steady_rad {
            return lead_rad;
        }
        self.steady_rad + (lead_rad - self.steady_rad) * (-t_above_s / self.settle_s).exp()
    }

    /// The lead a bias step must buy for `offset_rad` to be allowed after `t_above_s`
    /// above the steady limit (rad; the inverse of [`Hold::allowed_rad`]).
    pub fn lead_needed_rad(&self, offset_rad: f64, t_above_s: f64) -> f64 {
        if offset_rad <= self.steady_rad {
            return offset_rad;
        }
        self.steady_rad + (offset_rad - self.steady_rad) * (t_above_s / self.settle_s).exp()
    }

    /// How long an offset of `offset_rad` may be held when a bias step buys `lead_rad`
    /// (s; infinite at or below the steady limit, 0 beyond the lead).
    pub fn time_allowed_s(&self, offset_rad: f64, lead_rad: f64) -> f64 {
        if offset_rad <= self.steady_rad {
            f64::INFINITY
        } else if offset_rad >= lead_rad {
            0.0
        } else {
            self.settle_s * ((lead_rad - self.steady_rad) / (offset_rad - self.steady_rad)).ln()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_allowance_above_the_steady_hold_decays_with_the_settling_time() {
        let h = HoldConfig {
            steady_rad: 0.3,
            amplitude_v: 1.0,
            settle_s: 10.0,
        }
        .validate()
        .unwrap();
        assert_eq!(h.allowed_rad(0.5, 0.0), 0.5);
        assert!((h.allowed_rad(0.5, 10.0) - (0.3 + 0.2 / std::f64::consts::E)).abs() < 1e-12);
        assert!((h.allowed_rad(0.5, 1e6) - 0.3).abs() < 1e-12);
        // A lead below the steady hold is all there is.
        assert_eq!(h.allowed_rad(0.2, 100.0), 0.2);
        // Inverse pair.
        let need = h.lead_needed_rad(0.4, 5.0);
        assert!((h.allowed_rad(need, 5.0) - 0.4).abs() < 1e-12);
        assert!((h.time_allowed_s(0.4, 0.5) - 10.0 * 2f64.ln()).abs() < 1e-12);
        assert_eq!(h.time_allowed_s(0.25, 0.5), f64::INFINITY);
        assert!(HoldConfig {
            settle_s: 0.0,
            ..HoldConfig {
                steady_rad: 0.3,
                amplitude_v: 1.0,
                settle_s: 1.0
            }
        }
        .validate()
        .is_err());
    }
}
