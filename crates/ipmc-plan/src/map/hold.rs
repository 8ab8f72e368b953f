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
//! then turns but the course does not follow, and the vehicle crawls (docs/planning-evidence.md,
//! obstacles-100). So the offset that can be held for any length of time is
//!
//!   steady = the largest established course lead at the amplitude left at the bias
//!            limit (the controller's amplitude reserve),
//!
//! and more, up to the frontier's lead at the planned speed, only for a while: the
//! allowance above `steady` decays as `exp(-t / settle_s)` with the time `t` the offset
//! has been above it, `settle_s` the time the course takes to follow a bias step (the
//! envelope's course lag, `lead_time_s` at cruise: the transient a step buys before the
//! course has settled; beyond it the loop is at the bias limit, where only the steady hold
//! is established). The planner checks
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
    /// Time constant of the allowance above `steady_rad`, s (the envelope's course lag
    /// at cruise, `head_lead.course_lag_s`).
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

/// The hold rule in path-length units, for the searches. A search does not know the
/// speeds yet, so a held offset passes when some frontier speed flies it: at speed `v`
/// with lead `L(v)` an offset `o` above the steady hold lasts
/// `v settle_s ln((L(v) - steady) / (o - steady))` metres (the schedule, which knows the
/// speeds, checks it again).
#[derive(Debug, Clone, PartialEq)]
pub struct HeldModel {
    /// Offset held for any length of time, rad.
    pub steady_rad: f64,
    /// The usable lead at each frontier speed: `(speed m/s, lead rad)`.
    pub leads: Vec<(f64, f64)>,
    /// Distance over which the bias-free heading catches up with a held heading, m
    /// (the map's cruise x the catch-up time constant `lead / creep` there).
    pub catch_up_m: f64,
    /// Time constant of the allowance above the steady hold, s.
    pub settle_s: f64,
}

impl HeldModel {
    /// The offset after a piece of `ds_m` that turns the heading by `dpsi_rad`, from
    /// `offset_rad`: the first-order catch-up `o' = o exp(-ds / catch_up) + dpsi`.
    pub fn offset_after(&self, offset_rad: f64, dpsi_rad: f64, ds_m: f64) -> f64 {
        let a = if self.catch_up_m.is_finite() {
            (-ds_m / self.catch_up_m).exp()
        } else {
            1.0
        };
        offset_rad * a + dpsi_rad
    }

    /// Whether an offset `offset_rad` held `above_m` beyond the steady hold is flyable at
    /// some frontier speed.
    pub fn allows(&self, offset_rad: f64, above_m: f64) -> bool {
        let o = offset_rad.abs();
        if o <= self.steady_rad + 1e-12 {
            return self.leads.iter().any(|(_, l)| *l + 1e-9 >= o);
        }
        self.leads.iter().any(|&(v, l)| {
            l + 1e-9 >= o
                && above_m
                    <= v * self.settle_s
                        * ((l - self.steady_rad) / (o - self.steady_rad))
                            .max(1.0)
                            .ln()
                        + 1e-12
        })
    }
}

/// The offset from the bias-free heading at a point of a search, and how far it has
/// been beyond the steady hold.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HeldState {
    /// Planned heading minus the modelled bias-free heading, rad.
    pub offset_rad: f64,
    /// Distance beyond the steady hold without a break, m.
    pub above_m: f64,
}

/// The state after a piece of `ds_m` that turns the heading by `dpsi_rad` (the same
/// first-order catch-up as the schedule: `o' = o exp(-ds / catch_up) + dpsi`), or `None`
/// when no speed holds the offset that long. Without a model every piece passes.
pub fn advance_held(
    model: Option<&HeldModel>,
    st: &HeldState,
    dpsi_rad: f64,
    ds_m: f64,
) -> Option<HeldState> {
    let Some(m) = model else {
        return Some(*st);
    };
    let o = m.offset_after(st.offset_rad, dpsi_rad, ds_m);
    // A piece that crosses the steady hold counts its part beyond it (the offset changes
    // about linearly along a piece): a 20-40 mm lattice arc that ends beyond the hold has
    // already held the offset there for most of its length, which the schedule's samples
    // see (without this, tuning maps 11, 44 and 55 got paths the schedule refused).
    let (o0, o1) = (st.offset_rad.abs(), o.abs());
    let above_m = if o1 <= m.steady_rad {
        0.0
    } else if o0 > m.steady_rad {
        st.above_m + ds_m
    } else {
        ds_m * (o1 - m.steady_rad) / (o1 - o0)
    };
    m.allows(o, above_m).then_some(HeldState {
        offset_rad: o,
        above_m,
    })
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

    #[test]
    fn a_search_drops_the_piece_that_holds_an_offset_too_long() {
        // One speed, 10 mm/s x 5 s: the allowance decays over 50 mm.
        let m = HeldModel {
            steady_rad: 0.3,
            leads: vec![(0.01, 0.5)],
            catch_up_m: f64::INFINITY,
            settle_s: 5.0,
        };
        // A turn to 0.4 rad is allowed at once; held, the allowance decays to 0.3 + 0.2
        // exp(-d / 0.05), below 0.4 after 0.05 ln 2 = 34.7 mm.
        let mut st = advance_held(Some(&m), &HeldState::default(), 0.4, 0.005).unwrap();
        let mut held_m: f64 = 0.0;
        while let Some(next) = advance_held(Some(&m), &st, 0.0, 0.005) {
            st = next;
            held_m += 0.005;
            assert!(held_m < 1.0, "never refused");
        }
        assert!((held_m - 0.030).abs() < 1e-9, "{held_m}");
        // Beyond the lead at once: refused; below the steady hold: never.
        assert!(advance_held(Some(&m), &HeldState::default(), 0.6, 0.005).is_none());
        let low = advance_held(Some(&m), &HeldState::default(), 0.25, 0.005).unwrap();
        assert_eq!(
            advance_held(Some(&m), &low, 0.0, 10.0).unwrap().above_m,
            0.0
        );
        // A piece that crosses the steady hold counts its part beyond it: 0 -> 0.4 rad
        // over 20 mm is beyond 0.3 rad for its last quarter, 5 mm.
        let crossed = advance_held(Some(&m), &HeldState::default(), 0.4, 0.02).unwrap();
        assert!((crossed.above_m - 0.005).abs() < 1e-12, "{crossed:?}");
        // No model, no limit.
        assert!(advance_held(None, &HeldState::default(), 3.0, 0.005).is_some());
    }
}
