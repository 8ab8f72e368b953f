//! # ipmc-plan: obstacle-avoiding path planning for an IPMC-propelled vehicle (seed ch 7)
//!
//! The vehicle cannot swim backwards and turns with a bounded radius. Following ch 7.1.1,
//! it is a rectangle (head plus the largest fin deflection, R x w) shrunk to a line of
//! length R from its tail to its centre of mass, while every polygon obstacle is grown by
//! w/2 (the exact Minkowski sum with a disk, held as parry2d round convex shapes).
//!
//! - [`MapConfig`]: the map file schema (workspace, obstacles, start and goal, vehicle,
//!   Table 7.1 planner defaults, ch 7.2 timing); [`MapConfig::to_problem`] validates it.
//! - [`World`]: the grown obstacles, the penalty of eq 7.3-7.4, exact collision and
//!   clearance queries.
//! - [`greedy_search`]: the seed's angular search (eq 7.1, 7.2, 7.5, 7.6), with stall
//!   detection; [`hybrid_astar`]: the complete forward-only fallback with Dubins shots.
//! - [`plan`] / [`plan_map`]: greedy, fallback when needed, parry2d verification
//!   ([`verify_path`]) and the measures of a [`PlanReport`].
//! - [`discretize`]: the path as time references (ch 7.2) for the ch 5 controllers;
//!   [`SpeedSchedule`]: the same inside the vehicle's envelope ([`TurnLimits`], numbers
//!   from `ipmc envelope`): slower where the path turns sharply or holds a heading the
//!   bias must work for.
//! - [`PathTracker`], [`los_heading`], [`actual_path_clearance`], [`TrackingConfig`]: the
//!   geometry of following the path (ch 7.3, fig 7.6): cross-track distance, the optional
//!   line-of-sight heading correction, and the clearance of the path actually swum.
//!
//! The resolutions of the printed equations are in docs/planning.md.

mod error;
mod geometry;
mod map;
mod path;
mod planner;
mod schedule;
mod search;
mod timing;
mod track;
mod verify;
mod world;

pub use error::PlanError;
pub use geometry::{convex_decomposition, triangulate, unit, wrap_angle, Aabb, Vec2};
pub use map::{
    Fallback, FinEnvelope, HeadLead, HeadLeadConfig, Hold, HoldConfig, LatticeConfig, LeadState,
    MapConfig, Obstacle, ObstacleConfig, PlannerConfig, Pose, PoseConfig, Problem, TimingConfig,
    TurnLimitPoint, TurnLimits, TurnLimitsConfig, Vehicle, VehicleConfig, Workspace,
    WorkspaceConfig, YawRange,
};
pub use path::{Infeasibility, Path, PathSample, PlannerKind};
pub use planner::{plan, plan_map, PlanReport};
pub use schedule::SpeedSchedule;
pub use search::{
    dubins_length, dubins_paths, far_distance_terms, far_objective, greedy_search, hybrid_astar,
    near_objective, Candidate, DubinsPath, GreedyOutcome, GreedyResult, Piece, SearchFailure,
    Target, Weights,
};
pub use timing::{discretize, speed_profile, Reference, SpeedProfile};
pub use track::{
    actual_path_clearance, los_heading, BodyContact, PathClearance, PathTrack, PathTracker,
    Projection, TrackMode, TrackingConfig,
};
pub use verify::verify_path;
pub use world::{dilate_convex, ExpandedObstacle, ExpandedPart, Hit, SweptStep, World};
