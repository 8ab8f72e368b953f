//! The `tracking:` section of a map file: how `ipmc plan --track` follows the planned path.
//!
//! `seed` is the scheme of ch 7.3: the ch 5 controller (with the PI gains of ch 7) follows
//! the discretized speed and heading references of ch 7.2 and nothing else, so the position
//! is not fed back and the actual path drifts from the planned one. `los` keeps the speed
//! reference and replaces the heading reference by the line-of-sight heading
//! `psi = gamma(s*) - atan(e / Delta)` toward the planned path (see [`super::los_heading`]).

use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// Which references the tracking controller follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackMode {
    /// The seed's ch 7.3 scheme: speed and heading references in time only (default).
    #[default]
    Seed,
    /// Line-of-sight correction of the heading reference toward the planned path.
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
    0.05
}

fn default_window_m() -> f64 {
    0.10
}

/// How the vehicle follows the path (the map's `tracking:` section).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingConfig {
    /// `seed` or `los`. Default `seed`.
    #[serde(default)]
    pub mode: TrackMode,
    /// Look-ahead distance `Delta` of the line-of-sight law, m. Default 0.05 m: one
    /// centimetre off the path turns the heading reference by 11 degrees, and at the
    /// 4-5 mm/s cruise of the Table 7.1 example the offset decays with a time constant of
    /// about `Delta / v` = 10 s, slower than the heading loop, so the two do not fight.
    #[serde(default = "default_lookahead_m")]
    pub lookahead_m: f64,
    /// How far ahead of the last nearest point (arc length, m) the nearest point may jump
    /// in one update. Default 0.10 m. The search is local so that a path passing near
    /// itself never snaps the vehicle to a later (or earlier) part of it.
    #[serde(default = "default_window_m")]
    pub search_window_m: f64,
}

impl Default for TrackingConfig {
    fn default() -> Self {
        Self {
            mode: TrackMode::default(),
            lookahead_m: default_lookahead_m(),
            search_window_m: default_window_m(),
        }
    }
}

impl TrackingConfig {
    /// Checks the numbers; errors name the field under `tracking`.
    pub fn validate(&self) -> Result<(), PlanError> {
        for (field, v) in [
            ("tracking.lookahead_m", self.lookahead_m),
            ("tracking.search_window_m", self.search_window_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PlanError::config(
                    field,
                    format!("{v} is not a positive distance in metres"),
                    "use a positive value such as 0.05 (the default look-ahead) or 0.10 (the default window)",
                ));
            }
        }
        Ok(())
    }
}
