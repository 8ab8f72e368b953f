//! Closed-loop runs of a controller against a plant: a linear plant sampled exactly
//! ([`run_linear`]), or any [`Vehicle`] (the nonlinear simulator, a real vehicle) with a
//! measurement filter ([`run`]); and their record.

mod linear;
mod record;
mod run;
mod sim_vehicle;
mod vehicle;

pub use linear::{run_linear, LinearRunOptions};
pub use record::{ClosedLoopRecord, LoopSample};
pub use run::{run, ClosedLoopConfig, MeasurementFilter};
pub use sim_vehicle::SimVehicle;
pub use vehicle::{LinearSample, LinearVehicle, Vehicle};
