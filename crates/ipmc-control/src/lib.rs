//! # ipmc-control
//!
//! Speed and heading control of an IPMC-propelled vehicle, after the seed dissertation's
//! chapters 5, 6 and 8. The vehicle is steered through the amplitude `A` and bias `B` of the
//! fin voltage `V = B + A sin(2 pi f t)`; the outputs are the speed `v_h` (eq 5.1) and the
//! heading `phi`.
//!
//! - [`lti`]: transfer functions, state-space realizations, minimal realization,
//!   discretization and exact simulation of linear plants.
//! - [`plant`]: the linear plant `G(s)` of eq 6.6/8.1 as data (plant files, the seed's
//!   printed plants by name).

mod error;
pub mod lti;
pub mod plant;
pub mod controller;
pub mod speed_yaw;
pub mod decoupling;
pub mod mrac;
pub mod closed_loop;
pub mod metrics;
pub mod reference;

pub use error::{require_finite, require_non_negative, require_positive, ControlError};
