//! # ipmc-control
//!
//! Speed and heading control of an IPMC-propelled vehicle, after the seed dissertation's
//! chapters 5, 6 and 8. The vehicle is steered through the amplitude `A` and bias `B` of the
//! fin voltage `V = B + A sin(2 pi f t)`; the outputs are the speed `v_h` (eq 5.1) and the
//! heading `phi`.
//!
//! - [`lti`]: transfer functions, state-space realizations, minimal realization,
//!   discretization and exact simulation of linear plants.

mod error;
pub mod lti;

pub use error::{require_finite, require_non_negative, require_positive, ControlError};
