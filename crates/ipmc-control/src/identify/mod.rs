//! Ch 6.1: identification of the linear plant `G(s)` from step experiments on the nonlinear
//! vehicle model, by simulation-error minimization.

mod experiments;
mod fit;

pub use experiments::{run_experiment, Experiment, ExperimentRecord, PlantExperimentsConfig};
pub use fit::{identify_plant, EntryIdentification, PlantIdentification};
