//! Ch 6: the non-interacting (decoupling) controller `D = G^{-1} Q (I - Q)^{-1}` designed from
//! any linear plant, realized, discretized and run with limits and anti-windup.

mod config;
mod controller;
mod design;

pub use config::DecouplingConfig;
pub use controller::DecouplingController;
pub use design::{design, DecouplingDesign, DesiredResponseConfig};
