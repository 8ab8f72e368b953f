//! Where the body is on a planned path: the head's yaw leads the path's tangent (the
//! course) in and after a turn, and wobbles with every stroke (`turn_limits.head_lead`,
//! filled in by `ipmc plan` from `ipmc envelope`).
//!
//! The planner places the R x w body along the tangent of the centre-of-mass path, but the
//! vehicle's course follows its head with a lag: on the tethered vehicle a bias step turns
//! the head within a second and the course reaches 63 % of that turn after the envelope's
//! `lead_time_s` (1.2-1.8 s at cruise), and the head then stays ahead of the course by the
//! steady sideslip, which the envelope measures as about `slip_time_s` x the yaw rate
//! (8.6-9.2 s at A = 2.5 V). So on an arc of curvature kappa flown at speed v the head
//! leads the tangent into the turn by about
//!
//!   delta(kappa) = v kappa lag + steady slip,
//!
//! and after the arc that lead decays over the distance v x `slip_time_s`. The body's yaw
//! is then anywhere between the tangent and tangent + delta, plus the stroke's wobble on
//! both sides. The collision tests sweep the body over that angular range.
//!
//! **The lead held at the bias limit.** While the plan holds its course an offset `o` from
//! the bias-free heading (the hold rule, `hold.rs`), the heading loop needs a bias that
//! grows with `o`; at the hold rule's steady level (`limit_offset_rad`: the largest course
//! lead the bias establishes at the amplitude left at its limit) it sits at its limit. The
//! head then turns as far as a bias step takes it (the envelope's largest established
//! lead) while the course holds only the steady level, so the head leads the course by
//! `limit_lead_rad` = largest lead - steady level, for as long as the offset is held, not
//! only through the turn-in (docs/planning-evidence.md: 11 deg held for 40 s on tuning
//! map 77 against 11.4 deg here). Below the limit the lead grows with the bias, taken as
//! proportional to the offset:
//!
//!   delta_held(o) = limit_lead_rad min(1, |o| / limit_offset_rad), on the side of o.

use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// `vehicle.turn_limits.head_lead`: the envelope's numbers for the head's lead over its
/// course, at the speed the map is planned for.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HeadLeadConfig {
    /// Cruise speed the times are turned into distances with, m/s (`ipmc plan`: the
    /// straight-line cruise of the map, start-goal distance over 90 % of the span).
    pub speed_mps: f64,
    /// Time for the course to follow the head (63 % of a bias step's turn), s: the
    /// envelope's `lead_time_s` at cruise.
    pub course_lag_s: f64,
    /// Steady sideslip per yaw rate (`slip / yaw rate` of the envelope's turns), s: how
    /// long the head's lead lasts after a turn (its decay time constant).
    pub slip_time_s: f64,
    /// Largest steady sideslip of an established turn at cruise, rad.
    pub steady_slip_rad: f64,
    /// Half the peak-to-peak yaw of the head within one stroke, rad.
    pub wobble_rad: f64,
    /// The head's lead over its course while the bias sits at its limit, rad: the
    /// envelope's largest established course lead minus the hold rule's steady level
    /// (`ipmc plan`; default 0, no held lead).
    #[serde(default)]
    pub limit_lead_rad: f64,
    /// Course offset from the bias-free heading at which the bias reaches its limit, rad:
    /// the hold rule's `steady_rad` (`ipmc plan`; default 0, no held lead).
    #[serde(default)]
    pub limit_offset_rad: f64,
}

impl HeadLeadConfig {
    /// Checks the numbers and turns times into distances.
    pub fn validate(&self) -> Result<HeadLead, PlanError> {
        let all = [
            self.speed_mps,
            self.course_lag_s,
            self.slip_time_s,
            self.steady_slip_rad,
            self.wobble_rad,
            self.limit_lead_rad,
            self.limit_offset_rad,
        ];
        if !all.iter().all(|v| v.is_finite() && *v >= 0.0) || self.speed_mps <= 0.0 {
            return Err(PlanError::config(
                "vehicle.turn_limits.head_lead",
                format!("{self:?} has a negative, zero-speed or non-finite entry"),
                "give speed_mps > 0 and course_lag_s, slip_time_s, steady_slip_rad, wobble_rad, limit_lead_rad, limit_offset_rad >= 0 (ipmc plan fills them from ipmc envelope)",
            ));
        }
        let held = self.steady_slip_rad.max(self.limit_lead_rad);
        if held + self.wobble_rad > 0.5 {
            return Err(PlanError::config(
                "vehicle.turn_limits.head_lead",
                format!(
                    "steady slip or held lead + wobble = {:.1} deg is more than the 28.6 deg the swept test covers",
                    (held + self.wobble_rad).to_degrees()
                ),
                "check the envelope: a head that far off its course is not swimming forward",
            ));
        }
        Ok(HeadLead {
            gain_m: self.speed_mps * self.course_lag_s,
            decay_m: self.speed_mps * self.slip_time_s,
            steady_slip_rad: self.steady_slip_rad,
            wobble_rad: self.wobble_rad,
            limit_lead_rad: if self.limit_offset_rad > 0.0 {
                self.limit_lead_rad
            } else {
                0.0
            },
            limit_offset_rad: self.limit_offset_rad,
        })
    }
}

/// The validated head-lead model in path-length units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadLead {
    /// Lead per unit curvature, v x course lag (m).
    pub gain_m: f64,
    /// Distance over which the lead decays after a turn, v x slip time (m).
    pub decay_m: f64,
    /// Steady sideslip added in every turn (rad).
    pub steady_slip_rad: f64,
    /// Stroke wobble on both sides (rad).
    pub wobble_rad: f64,
    /// The head's lead over its course with the bias at its limit (rad).
    pub limit_lead_rad: f64,
    /// Held course offset at which the bias reaches its limit (rad).
    pub limit_offset_rad: f64,
}

/// How far the head may lead the tangent to each side at a point of the path (rad, >= 0).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LeadState {
    /// Lead to the left (counter-clockwise, a left turn's).
    pub left_rad: f64,
    /// Lead to the right.
    pub right_rad: f64,
}

/// The body's yaw relative to the path tangent over one piece of path: anywhere in
/// `[lo_rad, hi_rad]` (rad, `lo_rad <= 0 <= hi_rad`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct YawRange {
    /// Most clockwise offset (rad, <= 0).
    pub lo_rad: f64,
    /// Most counter-clockwise offset (rad, >= 0).
    pub hi_rad: f64,
}

impl YawRange {
    /// The body along the tangent (the seed's placement).
    pub const ALONG: YawRange = YawRange {
        lo_rad: 0.0,
        hi_rad: 0.0,
    };

    /// Width of the range (rad).
    pub fn width_rad(&self) -> f64 {
        self.hi_rad - self.lo_rad
    }
}

impl HeadLead {
    /// The head's lead into a turn of curvature `kappa` (1/m; 0 on a straight), rad.
    pub fn lead_for(&self, kappa_per_m: f64) -> f64 {
        if kappa_per_m.abs() < 1e-9 {
            0.0
        } else {
            self.gain_m * kappa_per_m.abs() + self.steady_slip_rad
        }
    }

    /// The head's lead over its course while the plan holds the course `offset_rad` from
    /// the bias-free heading (rad, >= 0; on the side of the offset): `limit_lead_rad`
    /// scaled by the share of the bias limit the offset needs.
    pub fn held_lead(&self, offset_rad: f64) -> f64 {
        if self.limit_offset_rad <= 0.0 {
            return 0.0;
        }
        self.limit_lead_rad * (offset_rad.abs() / self.limit_offset_rad).min(1.0)
    }

    /// The yaw range over a piece of curvature `kappa` entered with lead `st`: the lead
    /// left from before (it only decays along the piece) and the piece's own lead on its
    /// turning side, and the lead held at the held offsets at both ends of the piece
    /// (`held_rad`, planned heading minus the bias-free heading; the offset along a piece
    /// of constant curvature lies between its ends), widened by the wobble.
    pub fn range(&self, st: &LeadState, kappa_per_m: f64, held_rad: [f64; 2]) -> YawRange {
        let d = self.lead_for(kappa_per_m);
        let (mut left, mut right) = (st.left_rad, st.right_rad);
        if kappa_per_m > 0.0 {
            left = left.max(d);
        } else if kappa_per_m < 0.0 {
            right = right.max(d);
        }
        for o in held_rad {
            if o > 0.0 {
                left = left.max(self.held_lead(o));
            } else if o < 0.0 {
                right = right.max(self.held_lead(o));
            }
        }
        YawRange {
            lo_rad: -right - self.wobble_rad,
            hi_rad: left + self.wobble_rad,
        }
    }

    /// The lead after a piece of length `ds` (m) and curvature `kappa`: the old lead
    /// decayed over the piece, or the piece's own lead on its turning side if larger.
    /// Never more than [`HeadLead::range`] of the same piece, so checking each sub-step of
    /// an arc with its own range is covered by checking the arc with the arc's range.
    pub fn advance(&self, st: &LeadState, kappa_per_m: f64, ds_m: f64) -> LeadState {
        let decay = if self.decay_m > 0.0 {
            (-ds_m.abs() / self.decay_m).exp()
        } else {
            0.0
        };
        let d = self.lead_for(kappa_per_m);
        let mut next = LeadState {
            left_rad: st.left_rad * decay,
            right_rad: st.right_rad * decay,
        };
        if kappa_per_m > 0.0 {
            next.left_rad = next.left_rad.max(d);
        } else if kappa_per_m < 0.0 {
            next.right_rad = next.right_rad.max(d);
        }
        next
    }
}

/// The optional model as the searches use it: no model means the body along the tangent.
/// `held_rad`: the held course offsets at the piece's ends (zeros without a hold rule).
pub fn yaw_range(
    lead: Option<&HeadLead>,
    st: &LeadState,
    kappa_per_m: f64,
    held_rad: [f64; 2],
) -> YawRange {
    lead.map_or(YawRange::ALONG, |l| l.range(st, kappa_per_m, held_rad))
}

/// The lead after a piece; unchanged (zero) without a model.
pub fn advance_lead(
    lead: Option<&HeadLead>,
    st: &LeadState,
    kappa_per_m: f64,
    ds_m: f64,
) -> LeadState {
    lead.map_or(*st, |l| l.advance(st, kappa_per_m, ds_m))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lead model's numbers of these tests.
    fn config() -> HeadLeadConfig {
        HeadLeadConfig {
            speed_mps: 0.006,
            course_lag_s: 1.2,
            slip_time_s: 9.0,
            steady_slip_rad: 0.04,
            wobble_rad: 0.025,
            limit_lead_rad: 0.2,
            limit_offset_rad: 0.36,
        }
    }

    fn model() -> HeadLead {
        config().validate().unwrap()
    }

    #[test]
    fn the_head_leads_into_the_turn_and_the_lead_decays_after_it() {
        let m = model();
        let st = LeadState::default();
        // A left turn at 10 1/m: 0.006 x 1.2 x 10 + 0.04 = 0.112 rad to the left.
        let r = m.range(&st, 10.0, [0.0; 2]);
        assert!((r.hi_rad - (0.112 + 0.025)).abs() < 1e-12);
        assert!((r.lo_rad + 0.025).abs() < 1e-12);
        let after = m.advance(&st, 10.0, 0.02);
        assert!((after.left_rad - 0.112).abs() < 1e-12);
        // One decay length (54 mm) of straight later, 1/e of it is left.
        let later = m.advance(&after, 0.0, 0.054);
        assert!((later.left_rad - 0.112 / std::f64::consts::E).abs() < 1e-12);
        // A right turn keeps the left lead (decaying) and adds its own.
        let s = m.range(&later, -5.0, [0.0; 2]);
        assert!(s.hi_rad > 0.025 && s.lo_rad < -(0.076 + 0.025) + 1e-12);
    }

    #[test]
    fn sub_steps_never_need_more_than_the_whole_arc() {
        let m = model();
        let arc = m.range(&LeadState::default(), 19.0, [0.0; 2]);
        let mut st = LeadState::default();
        for _ in 0..4 {
            let r = m.range(&st, 19.0, [0.0; 2]);
            assert!(r.hi_rad <= arc.hi_rad && r.lo_rad >= arc.lo_rad);
            st = m.advance(&st, 19.0, 0.005);
        }
    }

    #[test]
    fn bad_numbers_are_refused() {
        let mut c = config();
        c.course_lag_s = -1.0;
        assert!(c.validate().is_err());
        c.course_lag_s = 1.2;
        c.steady_slip_rad = 1.0;
        assert!(c.validate().is_err());
        c.steady_slip_rad = 0.04;
        c.limit_lead_rad = 0.6;
        assert!(c.validate().is_err());
    }

    #[test]
    fn a_held_offset_keeps_the_head_ahead_of_its_course_after_the_turn() {
        let m = model();
        // Half the limit offset (0.18 of 0.36 rad) to the left: half the held lead, 0.1 rad.
        let r = m.range(&LeadState::default(), 0.0, [0.18, 0.18]);
        assert!((r.hi_rad - (0.1 + 0.025)).abs() < 1e-12);
        assert!((r.lo_rad + 0.025).abs() < 1e-12);
        // At and beyond the limit offset, the whole held lead; to the right for a right
        // offset; the larger of the two ends counts.
        let r = m.range(&LeadState::default(), 0.0, [-0.1, -0.5]);
        assert!((r.lo_rad + 0.2 + 0.025).abs() < 1e-12);
        assert!((r.hi_rad - 0.025).abs() < 1e-12);
        // Without the limit offset there is no held lead.
        let mut c = config();
        c.limit_offset_rad = 0.0;
        let r = c
            .validate()
            .unwrap()
            .range(&LeadState::default(), 0.0, [0.5, 0.5]);
        assert!((r.hi_rad - 0.025).abs() < 1e-12);
    }
}
