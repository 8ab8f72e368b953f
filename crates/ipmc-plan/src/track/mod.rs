//! Geometry of path following (seed ch 7.3, fig 7.6): where a vehicle is relative to the
//! path the planner made (arc length of the nearest path point, signed cross-track
//! distance, path tangent), the line-of-sight heading that steers it back onto the path,
//! and the clearance of the path it actually swam from the ORIGINAL obstacles.
//!
//! The closed loop itself (the nonlinear vehicle under the ch 5/7 controller) runs in the
//! command-line tool; this module only measures and steers geometrically, so it is tested
//! here on exact shapes.

mod clearance;
mod config;
mod projection;

pub use clearance::{actual_path_clearance, BodyContact, PathClearance};
pub use config::{TrackMode, TrackingConfig};
pub use projection::{los_heading, PathTrack, PathTracker, Projection};
