//! The `tracking:` section of a map file: how `ipmc plan --track` follows the planned path.
//!
//! `seed` is the scheme of ch 7.3: the ch 5 controller (with the PI gains of ch 7) follows
//! the discretized speed and heading references of ch 7.2 and nothing else, so the position
//! is not fed back and the actual path drifts from the planned one. `los` keeps the speed
//! reference and replaces the heading reference by the line-of-sight heading
//! `psi = gamma(s*) - atan(e / Delta)` toward the planned path (see [`super::los_heading`]),
//! and can correct the speed reference by the along-track lag behind the planned pace.

use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// Which references the tracking controller follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackMode {
    /// The seed's ch 7.3 scheme: speed and heading references in time only.
    Seed,
    /// Path following (default): the line-of-sight heading toward the planned path and,
    /// with the vehicle's envelope, the planned speed at the vehicle's progress along it;
    /// the run ends at the goal line.
    #[default]
    Los,
}

impl TrackMode {
    /// A short name for reports.
    pub fn name(&self) -> &'static str {
        match self {
            TrackMode::Seed => "seed (speed and heading references in time, ch 7.3)",
            TrackMode::Los => "los (heading reference corrected toward the planned path)",
        }
    }
}

fn default_lookahead_m() -> f64 {
    0.01
}

fn default_goal_lookahead_m() -> f64 {
    0.02
}

fn default_goal_zone_m() -> f64 {
    0.075
}

fn default_window_m() -> f64 {
    0.10
}

fn default_along_track_gain_per_s() -> f64 {
    0.0
}

/// How the vehicle follows the path (the map's `tracking:` section).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingConfig {
    /// `los` or `seed`. Default `los`.
    #[serde(default)]
    pub mode: TrackMode,
    /// Look-ahead distance `Delta` of the line-of-sight law, m. Default 0.01 m (0.02 m
    /// before issue 13's held-out check). The head leads its course in and after turns
    /// (sideslip and the course's lag), and a vehicle following `gamma - atan(e / Delta)`
    /// turns its course onto the path only when `atan(e / Delta)` supplies that lead: it
    /// settles at `e = Delta tan(lead)`. On the random tuning maps
    /// (`scenarios/maps/tuning/`) the lead reached 20 deg, so 0.02 m left the centre of
    /// mass 4.3-4.6 mm off the path, most of the 5 mm clearance margin; 0.01 m halves
    /// that (docs/planning-evidence.md, "held-out check"). 1 mm off the path turns the heading
    /// reference by 5.7 deg, and the offset decays with `Delta / v` = 1.5-2 s at 5-7 mm/s.
    #[serde(default = "default_lookahead_m")]
    pub lookahead_m: f64,
    /// The look-ahead at the goal, m. Default 0.02 m. Over the last `goal_zone_m` of the
    /// path the look-ahead blends linearly from `lookahead_m` to this: there the goal's
    /// heading tolerance (10 deg) matters more than the last millimetres of cross-track
    /// (2 cm are tolerated), and with 0.01 m the 2-3 mm a final turn leaves would turn the
    /// heading by 11-17 deg as the head crosses the goal line.
    #[serde(default = "default_goal_lookahead_m")]
    pub goal_lookahead_m: f64,
    /// Path length before the goal over which the look-ahead blends to
    /// `goal_lookahead_m`, m. Default 0.075 m, the planner's near-goal distance (Delta L of
    /// eq 7.6, where the seed's search starts to care about the goal heading).
    #[serde(default = "default_goal_zone_m")]
    pub goal_zone_m: f64,
    /// How far ahead of the last nearest point (arc length, m) the nearest point may jump
    /// in one update. Default 0.10 m. The search is local so that a path passing near
    /// itself never snaps the vehicle to a later (or earlier) part of it.
    #[serde(default = "default_window_m")]
    pub search_window_m: f64,
    /// `los` mode: speed-reference correction per metre of along-track lag behind the
    /// planned pace, (m/s) per m = 1/s. Default 0: the planned speed, as in the seed. With
    /// 0.05 a 2 cm lag asks for 1 mm/s more. The speed the controller measures is the magnitude of the
    /// head's velocity, which includes the stroke's sideways wobble, so a vehicle tracking
    /// the speed reference perfectly still falls behind the planned position; the corrected
    /// reference stays within the map's reachable speed range.
    #[serde(default = "default_along_track_gain_per_s")]
    pub along_track_gain_per_s: f64,
    /// `--replan`: the cross-track distance beyond which the vehicle counts as off the
    /// path and a new path is planned from its actual pose, m. Default 0.010 m, twice the
    /// 5 mm default clearance margin: beyond it the plan's margin no longer covers the
    /// body.
    #[serde(default = "default_replan_cross_track_m")]
    pub replan_cross_track_m: f64,
    /// `--replan`: the shortest time between two replans, s. Default 5 s (a new path
    /// starts at the vehicle, so the loop needs a few seconds to settle on it).
    #[serde(default = "default_replan_interval_s")]
    pub replan_interval_s: f64,
}

fn default_replan_cross_track_m() -> f64 {
    0.010
}

fn default_replan_interval_s() -> f64 {
    5.0
}

impl Default for TrackingConfig {
    fn default() -> Self {
        Self {
            mode: TrackMode::default(),
            lookahead_m: default_lookahead_m(),
            goal_lookahead_m: default_goal_lookahead_m(),
            goal_zone_m: default_goal_zone_m(),
            search_window_m: default_window_m(),
            along_track_gain_per_s: default_along_track_gain_per_s(),
            replan_cross_track_m: default_replan_cross_track_m(),
            replan_interval_s: default_replan_interval_s(),
        }
    }
}

impl TrackingConfig {
    /// The line-of-sight look-ahead at arc length `s_m` of a path `length_m` long, m:
    /// `lookahead_m`, blending linearly to `goal_lookahead_m` over the last `goal_zone_m`.
    pub fn lookahead_at(&self, s_m: f64, length_m: f64) -> f64 {
        let w = ((s_m - (length_m - self.goal_zone_m)) / self.goal_zone_m).clamp(0.0, 1.0);
        self.lookahead_m + w * (self.goal_lookahead_m - self.lookahead_m)
    }

    /// Checks the numbers; errors name the field under `tracking`.
    pub fn validate(&self) -> Result<(), PlanError> {
        for (field, v) in [
            ("tracking.lookahead_m", self.lookahead_m),
            ("tracking.goal_lookahead_m", self.goal_lookahead_m),
            ("tracking.goal_zone_m", self.goal_zone_m),
            ("tracking.search_window_m", self.search_window_m),
            ("tracking.replan_cross_track_m", self.replan_cross_track_m),
            ("tracking.replan_interval_s", self.replan_interval_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PlanError::config(
                    field,
                    format!("{v} is not a positive number"),
                    "use a positive value: the defaults are lookahead_m 0.01, goal_lookahead_m 0.02, goal_zone_m 0.075, search_window_m 0.10, replan_cross_track_m 0.010 and replan_interval_s 5",
                ));
            }
        }
        let g = self.along_track_gain_per_s;
        if !(g.is_finite() && g >= 0.0) {
            return Err(PlanError::config(
                "tracking.along_track_gain_per_s",
                format!("{g} is not a non-negative gain in 1/s"),
                "use 0 (no speed correction) or a small positive value such as 0.05",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_located_validation() {
        let c: TrackingConfig = serde_yaml::from_str("mode: los").unwrap();
        assert_eq!(c.mode, TrackMode::Los);
        assert_eq!(c.lookahead_m, 0.01);
        assert_eq!(c.lookahead_at(0.0, 1.0), 0.01);
        assert!((c.lookahead_at(1.0, 1.0) - 0.02).abs() < 1e-15);
        assert!((c.lookahead_at(1.0 - 0.0375, 1.0) - 0.015).abs() < 1e-12);
        assert_eq!(c.along_track_gain_per_s, 0.0);
        assert!(c.validate().is_ok());
        let bad = TrackingConfig {
            lookahead_m: 0.0,
            ..c
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(
            e.starts_with("tracking.lookahead_m: 0 is not a positive"),
            "{e}"
        );
        let bad = TrackingConfig {
            along_track_gain_per_s: -1.0,
            ..c
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("tracking.along_track_gain_per_s"), "{e}");
        assert!(serde_yaml::from_str::<TrackingConfig>("look_ahead_m: 1").is_err());
    }
}
