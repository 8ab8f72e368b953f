//! Linear plants: the 2x2 transfer matrix from amplitude and bias to speed and heading
//! (eq 6.6, 8.1), loadable from a plant file or named after the seed's printed equations.

mod linear;
mod named;

pub use linear::{EntryFit, IdentificationSummary, LinearPlant, LinearPlantConfig, TfConfig};
pub use named::{NamedPlant, PlantSpec};
