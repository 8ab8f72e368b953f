//! # ipmc-model
//!
//! The physics of a small underwater vehicle propelled by an IPMC (ionic polymer-metal
//! composite) fin, after the seed dissertation's chapters 2-4:
//!
//! - [`electro`]: the RC charge model and the moment model with back-relaxation,
//!   `u_i/V_i = K_u C (tau_u2 s + 1)/((tau_Q s + 1)(tau_u s + 1))`, as the state space of
//!   eq 2.11-2.13, with the terminal current of eq 2.2 as an output.
//! - [`params`]: the seed's tables as named presets.
//!
//! Nothing in this crate reads files or prints: the command-line tool and the other
//! crates build on it.

pub mod electro;
mod error;
pub mod fit;
pub mod identify;
pub mod math;
pub mod params;

pub use error::{format_state, require_non_negative, require_positive, ModelError};
pub use params::{ElectricalParams, FinParams, HeadParams, HydroParams};
