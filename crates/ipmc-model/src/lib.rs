//! # ipmc-model
//!
//! The physics of a small underwater vehicle propelled by an IPMC (ionic polymer-metal
//! composite) fin, after the seed dissertation's chapters 2-4:
//!
//! - [`electro`]: the RC charge model and the moment model with back-relaxation,
//!   `u_i/V_i = K_u C (tau_u2 s + 1)/((tau_Q s + 1)(tau_u s + 1))`, as the state space of
//!   eq 2.11-2.13, with the terminal current of eq 2.2 as an output.
//! - [`beam`]: the large-deflection finite-element beam with a local frame per element
//!   (eq 3.1-3.12, 4.1-4.3).
//! - [`hydro`]: resistive fin forces and head drag (eq 4.10-4.14, 4.17-4.20).
//! - [`dynamics`]: the Lagrange equations of the strip and the vehicle (eq 3.19-3.20,
//!   4.9, 4.15-4.16), with the velocity-product terms the seed drops kept by default.
//! - [`input`]: sine, step, chirp, schedule and sampled drive voltages with saturation.
//! - [`effects`]: the seam for extra physical terms (yaw damping, tether, wall, ...).
//! - [`solver`]: error-controlled integrators (Rodas5P, ROS34PW2, Dormand-Prince 5(4)).
//! - [`sim`]: the simulator with fixed-rate output and the end-of-run summary.
//! - [`params`]: the seed's tables as named presets.
//!
//! The fitting lives in `ipmc-fit`, the measurement rendering and the diagnosis in
//! `ipmc-diagnose`. Nothing in this crate reads files or prints: the command-line tool and the other
//! crates build on it.

pub mod beam;
pub mod dynamics;
pub mod effects;
pub mod electro;
mod error;
pub mod hydro;
pub mod identify;
pub mod input;
pub mod math;
pub mod params;
pub mod sim;
pub mod solver;

pub use dynamics::{Medium, ModelConfig, ModelKind, Preset, Sample, VehicleModel};
pub use error::{format_state, require_non_negative, require_positive, ModelError};
pub use input::{InputConfig, SineDrive, VoltageSource};
pub use params::{ElectricalParams, FinParams, HeadParams, HydroParams};
