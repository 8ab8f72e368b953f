//! Running the model: the [`Simulator`] (step by step, for controllers and emulators) and
//! [`run`] (a whole open-loop run sampled at a fixed output rate, independent of the
//! integrator's internal step), with the end-of-run [`Summary`].

mod simulator;
mod summary;
mod top_modes;

pub use simulator::{run, Run, Simulator};
pub use summary::Summary;
