//! The controller interface ([`Controller`]), its measurement, reference and command types,
//! and the voltage limits shared by every controller.

mod limits;
mod types;

pub use limits::{LimitsConfig, VoltagePriority};
pub use types::{
    check_inputs, wrap_angle, Command, Controller, HeadingUnwrapper, Measurement, Reference,
    Saturation, Telemetry,
};
