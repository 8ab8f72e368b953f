//! Bench identification of a strip's constants (seed ch 3.2, 4.3.2-4.3.4): pure
//! functions from measured columns to constants with uncertainties, fit quality, and
//! the scenario fragment they belong in.
//!
//! - [`identify_electrical`]: `R1`, `R2`, `C`, `tau_Q` of eq 2.1-2.2 from voltage and
//!   current (Tables 3.4, 4.3), by output-error minimization.
//! - [`identify_moment`]: `K_u`, `tau_u`, `tau_u2` of eq 2.3/2.5 from the blocking force
//!   (eq 3.21; Tables 3.2, 4.3), with the evidence for relaxation.
//! - [`identify_drag`]: `C_dh` per speed by eq 4.14 and the polynomial of eq 4.20 from a
//!   towing rig (Fig. 4.14).
//! - [`identify_hydro`]: the polynomials of eq 4.17-4.18 from a CFD or tunnel table and
//!   the `C_t`, `C_n` curves of eq 4.19.
//!
//! Every result carries [`Estimate`]s (value, standard error), the NRMSE fit percentage
//! and a method that merges the constants into the parameter structs, which
//! [`ScenarioSnippet`] serializes in the shape a scenario accepts.
//!
//! All fits use the shared least-squares module [`ipmc_fit`].

mod data;
mod drag;
mod electrical;
mod error;
mod estimate;
mod hydro;
mod moment;
mod snippet;
#[cfg(test)]
mod synth;

pub use data::{
    check_columns, check_excitation, check_series, check_varies, MIN_EXCITATION_V, MIN_SAMPLES,
};
pub use drag::{identify_drag, DegreeCandidate, DragFit, DragOptions, SpeedPoint};
pub use electrical::{identify_electrical, simulate_current, ElectricalFit, ElectricalOptions};
pub use error::IdentifyError;
pub use estimate::Estimate;
pub use hydro::{identify_hydro, CoefficientPoint, HydroFit, HydroOptions};
pub use moment::{
    identify_moment, ModelEvidence, MomentFit, MomentModel, MomentModelFit, MomentOptions,
};
pub use snippet::{ModelSnippet, ScenarioSnippet};
