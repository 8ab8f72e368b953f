//! The map (ch 7.1.1): workspace bounds, polygon obstacles, start and goal poses, the
//! vehicle rectangle and the planner settings, as read from a map file, and their
//! validation into a [`Problem`] the planners can use.

mod config;
mod head_lead;
mod hold;
mod limits;
mod problem;
mod types;
mod validate;

pub use config::{
    Fallback, FinEnvelope, LatticeConfig, MapConfig, ObstacleConfig, PlannerConfig, PoseConfig,
    TimingConfig, VehicleConfig, WorkspaceConfig,
};
pub use head_lead::{advance_lead, yaw_range, HeadLead, HeadLeadConfig, LeadState, YawRange};
pub use hold::{advance_held, HeldModel, HeldState, Hold, HoldConfig};
pub use limits::{TurnLimitPoint, TurnLimits, TurnLimitsConfig};
pub use types::{Obstacle, Pose, Problem, Vehicle, Workspace};
