//! # ipmc-control
//!
//! Speed and heading control of an IPMC-propelled vehicle, after the seed dissertation's
//! chapters 5, 6 and 8. The vehicle is steered through the amplitude `A` and bias `B` of the
//! fin voltage `V = B + A sin(2 pi f t)` (fig 6.1, f = 2 Hz); the outputs are the speed `v_h`
//! (eq 5.1) and the heading `phi` (fig 6.2). Every tracking error is `e = reference - output`
//! (eq 6.8).
//!
//! - [`controller`]: the one discrete-time interface ([`Controller::step`]) that runs against
//!   a linear plant, the nonlinear simulator and the real vehicle, with its measurement,
//!   reference and command types and the voltage limits.
//! - [`speed_yaw`]: ch 5's proportional laws with the steady-amplitude feed-forward of
//!   eq 5.3, and the PI variant of ch 7.
//! - [`decoupling`]: ch 6's non-interacting controller `D = G^{-1} Q (I - Q)^{-1}`, designed
//!   from any linear plant, realized, discretized, with anti-windup.
//! - [`mrac`]: ch 8's MIMO output-feedback model reference adaptive control with the SDU
//!   factorization of the high-frequency gain.
//! - [`ControllerConfig`]: the `controller:` section of a scenario (`kind: ...`).
//! - [`identify`]: the step experiments of ch 6.1 on the nonlinear model and the fits of
//!   G11, G12, G22 (eq 6.1-6.5) by simulation-error minimization.
//! - [`plant`]: the linear plant `G(s)` of eq 6.6/8.1 as data (plant files, the seed's
//!   printed plants by name).
//! - [`lti`]: transfer functions, state-space realizations, minimal realization,
//!   discretization and exact simulation of linear plants.
//! - [`envelope`]: the manoeuvring envelope from the model (steady speed, yaw rate and
//!   turning radius against amplitude and bias within the voltage limits), for planning.
//! - [`reference`], [`closed_loop`], [`metrics`]: reference trajectories, closed-loop runs
//!   and their rise/settling time, overshoot, steady error, effort and saturation time.
//!
//! docs/control.md lists every equation, the typos of the printed derivations and how each
//! was resolved.

pub mod closed_loop;
mod config;
pub mod controller;
pub mod decoupling;
pub mod envelope;
mod error;
pub mod identify;
pub mod lti;
pub mod metrics;
pub mod mrac;
pub mod plant;
pub mod reference;
pub mod speed_yaw;

pub use config::ControllerConfig;
pub use controller::{Command, Controller, Measurement, Reference};
pub use error::{require_finite, require_non_negative, require_positive, ControlError};
