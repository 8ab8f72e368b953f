//! Ch 5: proportional speed and yaw control with the steady-state amplitude feed-forward of
//! eq 5.3, and the PI variant of ch 7.

mod config;
mod controller;
mod fit;
mod steady_amplitude;

pub use config::{HeadingResponse, PiConfig, ProportionalConfig, SpeedYawGains};
pub use controller::SpeedYawController;
pub use fit::{fit_steady_amplitude, SteadyAmplitudeFit};
pub use steady_amplitude::SteadyAmplitudeConfig;
