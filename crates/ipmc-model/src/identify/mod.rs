//! Bench identification of a strip's constants (seed ch 3.2, 4.3.2-4.3.4): pure
//! functions from measured columns to constants with uncertainties, fit quality, and
//! the scenario fragment they belong in.
//!
//! - [`identify_electrical`]: `R1`, `R2`, `C`, `tau_Q` of eq 2.1-2.2 from voltage and
//!   current (Tables 3.4, 4.3), by output-error minimization.
//!
//! All fits use the shared least-squares module [`crate::fit`].

mod data;
mod electrical;
mod error;
mod estimate;
mod moment;
mod snippet;
#[cfg(test)]
mod synth;

pub use data::{
    check_columns, check_excitation, check_series, check_varies, MIN_EXCITATION_V, MIN_SAMPLES,
};
pub use electrical::{identify_electrical, simulate_current, ElectricalFit, ElectricalOptions};
pub use error::IdentifyError;
pub use estimate::Estimate;
pub use moment::{
    identify_moment, ModelEvidence, MomentFit, MomentModel, MomentModelFit, MomentOptions,
};
pub use snippet::{ModelSnippet, ScenarioSnippet};
