//! Equations of motion of the clamped strip (eq 3.19-3.20) and of the vehicle
//! (eq 4.9, 4.15-4.16), derived by Lagrange with the configuration-dependent mass matrix.
//!
//! The state is `y = [q, q', Z]`: the generalized coordinates of eq 4.9, their rates, and
//! the electrical states of eq 2.11.

mod cholesky;
mod config;
mod model;
mod sample;

pub use cholesky::cholesky_solve_in_place;
pub use config::{Medium, ModelConfig, ModelKind, Preset};
pub use model::{Energy, VehicleModel};
pub use sample::Sample;
