//! The vehicle's manoeuvring envelope as plain numbers (`vehicle.turn_limits` of a map, or
//! filled in by `ipmc plan` from `ipmc envelope`): the planner never sees the model.
//!
//! On the seed's vehicle a bias step turns the course within one or two seconds by an angle
//! that grows with the bias (the lead), after which it only creeps at the steady yaw rate.
//! A planned heading therefore has two limits at each speed: how sharply it may turn (the
//! lead over the distance swum while it builds up, a curvature) and how far it may stay
//! from the bias-free heading, which creeps after it with the time constant
//! `lead / creep`. Both shrink with speed: the faster the fin beats, the less of the 5 V
//! peak is left to the bias (eq 5.5).

use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// One frontier point of the envelope.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TurnLimitPoint {
    /// Steady speed, m/s.
    pub speed_mps: f64,
    /// Largest curvature of a turn at this speed or below, 1/m.
    pub curvature_per_m: f64,
    /// Largest course change a held bias buys at this speed or below, rad.
    pub lead_rad: f64,
    /// Steady yaw rate at that bias, rad/s (how fast the bias-free heading follows).
    pub creep_rad_s: f64,
}

/// `vehicle.turn_limits`: the envelope's numbers and how much of them a plan may use.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TurnLimitsConfig {
    /// Where the numbers come from (shown in reports). Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// Frontier points in increasing speed (as `ipmc envelope` prints them).
    pub points: Vec<TurnLimitPoint>,
    /// Slowest and fastest straight speed of the vehicle, m/s.
    pub straight_speed_range_mps: [f64; 2],
    /// Fraction of the envelope's curvature and lead a plan may use, leaving the rest to
    /// the feedback that corrects tracking errors (dimensionless, 0-1). Default 0.7.
    #[serde(default = "default_use")]
    pub use_fraction: f64,
    /// Fraction of the course lead a plan may hold from the bias-free heading
    /// (dimensionless, 0-1). Default 1. Only leads of established turns count (a point
    /// whose course never reached 63 % of its lead has no curvature, and its lead is the
    /// head's, not the course's). In closed loop from a cruise the head held at most
    /// 28-39 deg from its bias-free heading at the 4 V bias limit, about the largest
    /// established lead (34 deg), so the whole of it is usable; a smaller fraction
    /// refuses maps the tethered vehicle flies (docs/planning.md).
    #[serde(default = "default_lead_use")]
    pub lead_use_fraction: f64,
    /// How far the head's yaw leads the path's tangent in and after turns, and its stroke
    /// wobble: the planner sweeps the body over that range instead of placing it along
    /// the tangent (docs/planning.md). Default: none (the body along the tangent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub head_lead: Option<super::head_lead::HeadLeadConfig>,
    /// How long the closed loop holds a course offset beyond the steady hold (the
    /// course lead at the amplitude left at the bias limit; docs/planning-evidence.md). Default:
    /// none (a bias step's lead is held for any length of time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold: Option<super::hold::HoldConfig>,
}

fn default_use() -> f64 {
    0.7
}

fn default_lead_use() -> f64 {
    1.0
}

/// Validated turn limits, with the use fraction applied.
#[derive(Debug, Clone, PartialEq)]
pub struct TurnLimits {
    points: Vec<TurnLimitPoint>,
    /// Slowest straight speed, m/s.
    pub speed_min_mps: f64,
    /// Fastest straight speed, m/s.
    pub speed_max_mps: f64,
    /// Where the numbers come from.
    pub source: Option<String>,
    /// The head's lead over its course, when known.
    pub head_lead: Option<super::head_lead::HeadLead>,
    /// How long an offset beyond the steady hold may be held, when known.
    pub hold: Option<super::hold::Hold>,
    /// The same in path-length units at the map's cruise (`head_lead.speed_mps`), for
    /// the searches; `None` without a hold rule or a cruise.
    pub held: Option<super::hold::HeldModel>,
}

impl TurnLimitsConfig {
    /// Checks the numbers and applies the use fraction.
    pub fn validate(&self) -> Result<TurnLimits, PlanError> {
        let u = self.use_fraction;
        let lead_u = self.lead_use_fraction;
        if !(lead_u.is_finite() && lead_u > 0.0 && lead_u <= 1.0) {
            return Err(PlanError::config(
                "vehicle.turn_limits.lead_use_fraction",
                format!("{lead_u} is not in (0, 1]"),
                "the default 1 uses the whole established course lead",
            ));
        }
        if !(u.is_finite() && u > 0.0 && u <= 1.0) {
            return Err(PlanError::config(
                "vehicle.turn_limits.use_fraction",
                format!("{u} is not in (0, 1]"),
                "the default 0.7 leaves 30 % of the bias to the feedback",
            ));
        }
        if self.points.is_empty() {
            return Err(PlanError::config(
                "vehicle.turn_limits.points",
                "is empty",
                "paste the frontier `ipmc envelope` prints, or leave turn_limits out",
            ));
        }
        for (k, p) in self.points.iter().enumerate() {
            let ok = [p.speed_mps, p.curvature_per_m, p.lead_rad, p.creep_rad_s]
                .iter()
                .all(|v| v.is_finite() && *v >= 0.0)
                && p.speed_mps > 0.0;
            if !ok {
                return Err(PlanError::config(
                    &format!("vehicle.turn_limits.points[{k}]"),
                    format!("{p:?} has a negative, zero-speed or non-finite entry"),
                    "give speed_mps > 0 and curvature_per_m, lead_rad, creep_rad_s >= 0",
                ));
            }
        }
        let [lo, hi] = self.straight_speed_range_mps;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi >= lo) {
            return Err(PlanError::config(
                "vehicle.turn_limits.straight_speed_range_mps",
                format!("[{lo}, {hi}] is not an increasing pair of positive speeds"),
                "give [slowest, fastest] straight speed in m/s",
            ));
        }
        let points = self
            .points
            .iter()
            .map(|p| TurnLimitPoint {
                curvature_per_m: u * p.curvature_per_m,
                // A lead without a curvature is the head's: the course never established
                // the turn within the measurement, so it buys no course offset.
                lead_rad: if p.curvature_per_m > 0.0 {
                    lead_u * p.lead_rad
                } else {
                    0.0
                },
                ..*p
            })
            .collect();
        let head_lead = self.head_lead.as_ref().map(|h| h.validate()).transpose()?;
        let hold = self.hold.as_ref().map(|h| h.validate()).transpose()?;
        let mut limits = TurnLimits {
            hold,
            held: None,
            points,
            speed_min_mps: lo,
            speed_max_mps: hi,
            source: self.source.clone(),
            head_lead,
        };
        if let (Some(h), Some(c)) = (hold, self.head_lead.as_ref()) {
            let v = c.speed_mps;
            let (_, tc) = limits.lead_at(v);
            let leads = limits
                .points
                .iter()
                .map(|p| (p.speed_mps, limits.lead_at(p.speed_mps).0))
                .collect();
            limits.held = Some(super::hold::HeldModel {
                steady_rad: h.steady_rad,
                leads,
                catch_up_m: v * tc,
                settle_s: h.settle_s,
            });
        }
        Ok(limits)
    }
}

impl TurnLimits {
    /// Largest usable curvature at speed `v` (1/m): the best point at `v` or faster.
    pub fn max_curvature_at(&self, speed_mps: f64) -> f64 {
        self.points
            .iter()
            .filter(|p| p.speed_mps >= speed_mps)
            .map(|p| p.curvature_per_m)
            .fold(0.0, f64::max)
    }

    /// Largest usable course lead at speed `v` (rad) and the catch-up time constant
    /// `lead / creep` of the point that holds it (s; infinite without creep).
    pub fn lead_at(&self, speed_mps: f64) -> (f64, f64) {
        let best = self
            .points
            .iter()
            .filter(|p| p.speed_mps >= speed_mps)
            .max_by(|a, b| a.lead_rad.total_cmp(&b.lead_rad));
        match best {
            Some(p) if p.creep_rad_s > 0.0 => (p.lead_rad, p.lead_rad / p.creep_rad_s),
            Some(p) => (p.lead_rad, f64::INFINITY),
            None => (0.0, f64::INFINITY),
        }
    }

    /// The fastest frontier speed at which both a curvature and a course offset from the
    /// bias-free heading are within the limits; `None` when no speed allows them.
    pub fn speed_for(&self, curvature_per_m: f64, offset_rad: f64) -> Option<f64> {
        self.points
            .iter()
            .filter(|p| {
                self.max_curvature_at(p.speed_mps) >= curvature_per_m
                    && self.lead_at(p.speed_mps).0 >= offset_rad
            })
            .map(|p| p.speed_mps)
            .reduce(f64::max)
    }

    /// The tightest usable curvature (1/m) and the largest usable lead (rad).
    pub fn extremes(&self) -> (f64, f64) {
        let k = self
            .points
            .iter()
            .map(|p| p.curvature_per_m)
            .fold(0.0, f64::max);
        let l = self.points.iter().map(|p| p.lead_rad).fold(0.0, f64::max);
        (k, l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> TurnLimitsConfig {
        TurnLimitsConfig {
            source: None,
            points: vec![
                TurnLimitPoint {
                    speed_mps: 0.002,
                    curvature_per_m: 100.0,
                    lead_rad: 1.5,
                    creep_rad_s: 0.006,
                },
                TurnLimitPoint {
                    speed_mps: 0.0044,
                    curvature_per_m: 50.0,
                    lead_rad: 0.6,
                    creep_rad_s: 0.005,
                },
            ],
            straight_speed_range_mps: [0.0006, 0.014],
            use_fraction: 0.5,
            lead_use_fraction: 0.5,
            head_lead: None,
            hold: None,
        }
    }

    #[test]
    fn limits_shrink_with_speed_and_the_use_fraction_applies() {
        let l = cfg().validate().unwrap();
        assert_eq!(l.max_curvature_at(0.001), 50.0);
        assert_eq!(l.max_curvature_at(0.003), 25.0);
        assert_eq!(l.lead_at(0.003), (0.3, 60.0));
        assert_eq!(l.speed_for(10.0, 0.2), Some(0.0044));
        assert_eq!(l.speed_for(10.0, 0.5), Some(0.002));
        assert_eq!(l.speed_for(10.0, 0.8), None);
        let mut bad = cfg();
        bad.use_fraction = 1.5;
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("use_fraction"));
    }

    #[test]
    fn a_lead_without_an_established_turn_buys_no_course_offset() {
        // Regression: the tethered envelope's "no steady turn" points (A = 1 V, B = 4 V:
        // head lead 102 deg, course never established) let Table 7.1 plan a 38 deg held
        // offset that the closed loop, holding at most 28-39 deg, could not fly.
        let mut c = cfg();
        c.points[0].curvature_per_m = 0.0;
        let l = c.validate().unwrap();
        assert_eq!(l.lead_at(0.001).0, 0.3);
        assert_eq!(l.extremes().1, 0.3);
        assert_eq!(l.speed_for(0.0, 0.5), None);
    }
}
