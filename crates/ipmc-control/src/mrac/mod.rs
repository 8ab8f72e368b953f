//! Ch 8: MIMO output-feedback model reference adaptive control with SDU factorization of the
//! high-frequency gain.

mod config;
mod controller;
mod filters;
mod hfg;

pub use config::MracConfig;
pub use controller::MracController;
pub use filters::FilterBank;
pub use hfg::{analyze, design_plant, factorize, GainFactorization, MracStructure};
