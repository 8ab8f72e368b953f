//! The map file's schema (ch 7.1.1, Table 7.1). Units are in the key names; every struct
//! rejects unknown keys so a typo is reported instead of silently ignored.

use serde::{Deserialize, Serialize};

/// A planning problem as written in a map file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MapConfig {
    /// Free text describing the map (shown in reports). Default: none.
    #[serde(default)]
    pub description: Option<String>,
    /// The rectangular tank area the vehicle must stay inside.
    pub workspace: WorkspaceConfig,
    /// The vehicle rectangle and its turning limit.
    pub vehicle: VehicleConfig,
    /// Start pose of the centre of mass.
    pub start: PoseConfig,
    /// Goal pose of the centre of mass.
    pub goal: PoseConfig,
    /// Polygon obstacles (original, not expanded). Default: none.
    #[serde(default)]
    pub obstacles: Vec<ObstacleConfig>,
    /// Planner weights and steps. Default: Table 7.1.
    #[serde(default)]
    pub planner: PlannerConfig,
    /// Time discretization of the path (ch 7.2). Default: 300 s, eq 5.3 speed range.
    #[serde(default)]
    pub timing: TimingConfig,
    /// How `ipmc plan --track` follows the path (ch 7.3). Default: the seed's scheme,
    /// `mode: seed`.
    #[serde(default)]
    pub tracking: crate::track::TrackingConfig,
}

/// Workspace bounds in metres.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WorkspaceConfig {
    /// Left wall x (m).
    pub x_min_m: f64,
    /// Right wall x (m).
    pub x_max_m: f64,
    /// Bottom wall y (m).
    pub y_min_m: f64,
    /// Top wall y (m).
    pub y_max_m: f64,
}

/// A pose: centre of mass and heading (exactly one of `heading_deg`, `heading_rad`).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PoseConfig {
    /// Centre-of-mass x (m).
    pub x_m: f64,
    /// Centre-of-mass y (m).
    pub y_m: f64,
    /// Heading from +x, counter-clockwise (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_deg: Option<f64>,
    /// Heading from +x, counter-clockwise (radians).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_rad: Option<f64>,
}

/// One polygon obstacle.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleConfig {
    /// Name used in messages and drawings. Default: none (the index is used).
    #[serde(default)]
    pub name: Option<String>,
    /// Outline vertices `[x, y]` in metres, in order around the outline (either direction);
    /// convex or not, but simple (edges may not cross).
    pub vertices_m: Vec<[f64; 2]>,
    /// Holes are not supported: present only so that a map that has them gets a clear
    /// message instead of "unknown field". Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub holes_m: Option<Vec<Vec<[f64; 2]>>>,
}

/// The vehicle rectangle (head plus the largest fin deflection) and turning limit.
/// Give either `length_m` and `width_m`, or `envelope`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleConfig {
    /// Rectangle length R (m): from the tail to the centre of mass, the reference point
    /// the path is planned for. Table 7.1: 0.110 m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// Rectangle width w (m), enclosing the largest fin deflection. Table 7.1: 0.014 m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width_m: Option<f64>,
    /// The rectangle from the steady fin envelope for the commanded amplitude, as numbers
    /// (for example from the model's fin envelope). Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<FinEnvelope>,
    /// Smallest turning radius of the centre of mass the planner uses (m). Default: from
    /// `turn_limits` (the envelope's curvature at the path's mean speed), else 0.050 m
    /// (the seed's planner alone, docs/planning.md). With `turn_limits` a radius given
    /// here is a floor: the larger of the two is used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_turn_radius_m: Option<f64>,
    /// Extra clearance kept from every obstacle and wall (m), added to the half width when
    /// the obstacles are grown: the clearance the planned body keeps for tracking errors.
    /// Default 0.005 m (the line-of-sight tracking of the shipped maps stays within a few
    /// millimetres of the path, docs/planning.md); 0 is the seed's growth by the half width
    /// only.
    #[serde(default = "default_safety_margin_m")]
    pub safety_margin_m: f64,
    /// The vehicle's manoeuvring envelope as numbers (`ipmc envelope` prints them; `ipmc
    /// plan` fills them in from the vehicle scenario when absent). Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_limits: Option<super::limits::TurnLimitsConfig>,
}

/// Steady fin envelope: the vehicle rectangle is `head_length_m + fin_length_m` long and
/// `max(head_width_m, 2 fin_max_deflection_m)` wide.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FinEnvelope {
    /// Rigid head length from the centre of mass to the fin root (m).
    pub head_length_m: f64,
    /// Rigid head width (m).
    pub head_width_m: f64,
    /// Fin (IPMC strip) length (m); its projection on the body axis is never longer.
    pub fin_length_m: f64,
    /// Largest lateral deflection of any fin point from the body axis at steady state (m).
    pub fin_max_deflection_m: f64,
}

/// What to do when the greedy search stalls or misses the goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// Hybrid A* on a lattice of forward arcs with a Dubins final shot.
    HybridAStar,
    /// Report the stall and stop.
    None,
}

/// Planner weights and steps (Table 7.1) and the fallback lattice.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerConfig {
    /// Distance weight w1 of eq 7.2, 7.5, 7.6 (dimensionless). Default 100.
    #[serde(default = "default_w1")]
    pub w1: f64,
    /// Collision-penalty weight w2 of eq 7.5, 7.6 (dimensionless). Default 10.
    #[serde(default = "default_w2")]
    pub w2: f64,
    /// Orientation weight w3 of eq 7.6 (dimensionless). Default 1.
    #[serde(default = "default_w3")]
    pub w3: f64,
    /// Nearness distance Delta L switching eq 7.5 to eq 7.6 (m). Default 0.075.
    #[serde(default = "default_near_goal_distance_m")]
    pub near_goal_distance_m: f64,
    /// Advance per step Delta R (m). Default 0.005.
    #[serde(default = "default_step_m")]
    pub step_m: f64,
    /// Number of heading changes tried in [-theta_s, +theta_s] per step (odd, >= 3).
    /// Default 21.
    #[serde(default = "default_heading_candidates")]
    pub heading_candidates: usize,
    /// Look-ahead length (m): a candidate step is taken only if a forward arc of this
    /// length (straight, or turning at half or the full rate to either side) is free after
    /// it. 0 disables it (the
    /// seed's pure method). Default: a quarter turn, pi/2 x min_turn_radius_m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lookahead_m: Option<f64>,
    /// Goal reached when the centre of mass is this close (m). Default 0.010.
    #[serde(default = "default_goal_tolerance_m")]
    pub goal_tolerance_m: f64,
    /// Goal heading reached within this error (degrees). Default 5.
    #[serde(default = "default_goal_heading_tolerance_deg")]
    pub goal_heading_tolerance_deg: f64,
    /// Largest distance between the expanded obstacles' polygonal edges (used by the
    /// penalty of eq 7.3-7.4) and the exact rounded shape (m). Default 5e-5.
    #[serde(default = "default_edge_error_m")]
    pub edge_error_m: f64,
    /// Greedy step limit. Default: 4 x (straight distance + one full turn) / step_m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_greedy_steps: Option<usize>,
    /// Fallback planner. Default `hybrid_a_star`.
    #[serde(default = "default_fallback")]
    pub fallback: Fallback,
    /// Fallback lattice settings.
    #[serde(default)]
    pub lattice: LatticeConfig,
}

/// Settings of the hybrid-A* fallback.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeConfig {
    /// Grid cell for the closed set and the obstacle-aware distance heuristic (m).
    /// Default 0.010.
    #[serde(default = "default_cell_m")]
    pub cell_m: f64,
    /// Heading bins of the closed set. Default 72 (5 degrees).
    #[serde(default = "default_heading_bins")]
    pub heading_bins: usize,
    /// Length of one forward arc primitive (m). Default 0.020.
    #[serde(default = "default_primitive_length_m")]
    pub primitive_length_m: f64,
    /// Search budget: node expansions before giving up. Default 20000 (the shipped maps
    /// need under 500; exhausting the budget takes about 2 s on a laptop core).
    #[serde(default = "default_max_expansions")]
    pub max_expansions: usize,
    /// Search a lattice twice as coarse first (cells and primitives of double size, a
    /// tenth of the budget) and fall back to this one only when it finds nothing. Default
    /// true: on the Table 7.1 map the coarse pass plans in about a third of the time, the
    /// path 1 % longer; the same curvature set and the same exact collision checks apply.
    #[serde(default = "default_coarse_first")]
    pub coarse_first: bool,
}

fn default_coarse_first() -> bool {
    true
}

/// Time discretization (ch 7.2).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TimingConfig {
    /// Time to cover the whole path (s). Default 300 (the seed's example).
    #[serde(default = "default_time_span_s")]
    pub time_span_s: f64,
    /// Slowest reachable steady speed (m/s). Default 1.86e-3 (eq 5.3 validity).
    #[serde(default = "default_speed_min_mps")]
    pub speed_min_mps: f64,
    /// Fastest reachable steady speed (m/s). Default 10.6e-3 (eq 5.3 validity).
    #[serde(default = "default_speed_max_mps")]
    pub speed_max_mps: f64,
    /// Duration of the speed ramps at the start and the end (s). Default: 10 % of the span.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ramp_s: Option<f64>,
    /// Period of the reference samples (s). Default 0.5.
    #[serde(default = "default_sample_period_s")]
    pub sample_period_s: f64,
}

/// The planner's turning radius without an envelope (m): see docs/planning.md.
pub(crate) const SEED_MIN_TURN_RADIUS_M: f64 = 0.050;

fn default_safety_margin_m() -> f64 {
    0.005
}
fn default_w1() -> f64 {
    100.0
}
fn default_w2() -> f64 {
    10.0
}
fn default_w3() -> f64 {
    1.0
}
fn default_near_goal_distance_m() -> f64 {
    0.075
}
fn default_step_m() -> f64 {
    0.005
}
fn default_heading_candidates() -> usize {
    21
}
fn default_goal_tolerance_m() -> f64 {
    0.010
}
fn default_goal_heading_tolerance_deg() -> f64 {
    5.0
}
fn default_edge_error_m() -> f64 {
    5e-5
}
fn default_fallback() -> Fallback {
    Fallback::HybridAStar
}
fn default_cell_m() -> f64 {
    0.010
}
fn default_heading_bins() -> usize {
    72
}
fn default_primitive_length_m() -> f64 {
    0.020
}
fn default_max_expansions() -> usize {
    20_000
}
fn default_time_span_s() -> f64 {
    300.0
}
fn default_speed_min_mps() -> f64 {
    1.86e-3
}
fn default_speed_max_mps() -> f64 {
    10.6e-3
}
fn default_sample_period_s() -> f64 {
    0.5
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            w1: default_w1(),
            w2: default_w2(),
            w3: default_w3(),
            near_goal_distance_m: default_near_goal_distance_m(),
            step_m: default_step_m(),
            heading_candidates: default_heading_candidates(),
            lookahead_m: None,
            goal_tolerance_m: default_goal_tolerance_m(),
            goal_heading_tolerance_deg: default_goal_heading_tolerance_deg(),
            edge_error_m: default_edge_error_m(),
            max_greedy_steps: None,
            fallback: default_fallback(),
            lattice: LatticeConfig::default(),
        }
    }
}

impl Default for LatticeConfig {
    fn default() -> Self {
        Self {
            cell_m: default_cell_m(),
            heading_bins: default_heading_bins(),
            primitive_length_m: default_primitive_length_m(),
            coarse_first: default_coarse_first(),
            max_expansions: default_max_expansions(),
        }
    }
}

impl Default for TimingConfig {
    fn default() -> Self {
        Self {
            time_span_s: default_time_span_s(),
            speed_min_mps: default_speed_min_mps(),
            speed_max_mps: default_speed_max_mps(),
            ramp_s: None,
            sample_period_s: default_sample_period_s(),
        }
    }
}

impl PlannerConfig {
    /// Half-width theta_s of the heading search (rad): the heading change of a circular arc
    /// of radius `min_turn_radius_m` over one step Delta R, so that the greedy path never
    /// curves tighter than the vehicle can turn.
    pub fn search_half_angle_rad(&self, min_turn_radius_m: f64) -> f64 {
        self.step_m / min_turn_radius_m
    }

    /// The look-ahead length (m), resolving the default quarter turn.
    pub fn lookahead_length_m(&self, min_turn_radius_m: f64) -> f64 {
        self.lookahead_m
            .unwrap_or(std::f64::consts::FRAC_PI_2 * min_turn_radius_m)
    }
}

impl TimingConfig {
    /// The ramp duration (s), resolving the default 10 % of the span.
    pub fn ramp_duration_s(&self) -> f64 {
        self.ramp_s.unwrap_or(0.1 * self.time_span_s)
    }
}
