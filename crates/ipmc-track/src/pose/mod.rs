//! From the blobs to the vehicle's pose.

mod config;
mod pair;
mod tracker;

pub use config::{LedColour, TrackerConfig};
pub use pair::{choose_pair, Candidate, PairOutcome};
pub use tracker::{angle_diff, FrameResult, Missing, Pose, Tracker};
