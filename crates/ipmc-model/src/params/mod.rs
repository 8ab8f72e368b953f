//! Parameter sets of the seed, with their tables as named presets.
//!
//! Every struct documents each field's default and unit and derives secondary values in
//! methods (for example `R1 = tau_Q / C`), so scenarios only carry what the seed tabulates.

mod electrical;
mod fin;
mod head;
mod hydro;

pub use electrical::{ElectricalParams, K_U_CALIBRATION, TABLE_4_3_K_U};
pub use fin::FinParams;
pub use head::HeadParams;
pub use hydro::{poly_eval, HydroParams};
