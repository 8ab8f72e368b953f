//! Closed-loop runs of a controller against a plant, and their record.

mod linear;
mod record;

pub use linear::{run_linear, LinearRunOptions};
pub use record::{ClosedLoopRecord, LoopSample};
