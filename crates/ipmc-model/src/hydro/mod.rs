//! Hydrodynamics of the vehicle (seed ch 4.2-4.3): resistive normal and tangential forces
//! along the fin (eq 4.10-4.13) with coefficients from the CFD fits (eq 4.17-4.19), and the
//! head drag (eq 4.14, 4.20).

mod coefficient_table;
mod coefficients;
mod head_drag;
mod resistive;

pub use coefficient_table::CoefficientTable;
pub use coefficients::{FinCoefficients, ResistiveCoefficients};
pub use head_drag::{head_drag_force, head_drag_jacobian};
pub use resistive::{resistive_force, resistive_force_jacobian, ResistiveJacobian};
