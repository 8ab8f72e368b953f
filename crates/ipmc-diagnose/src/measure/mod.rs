//! Measured data: what a tank rig records, rendered from a simulation or read from a real
//! experiment, on its own clock and sampling.
//!
//! - [`Channel`]: the quantities a rig measures (`x_m`, `y_m`, `heading_rad` from the
//!   camera tracking the head's two LEDs (ch 4.6), `tip_x_m`, `tip_y_m` from the tip
//!   tracker of ch 3.3, `current_a`, `voltage_v` from the driver, `force_n` from the load
//!   cell of fig 3.5, `speed_mps`), with units, display scales and noise floors.
//! - [`Trajectory`]: a simulation's samples on a uniform grid, interpolated at any time
//!   (cubic Hermite for the head pose, which has its velocities; linear otherwise).
//! - [`MeasureSpec`]: an instrument description such as
//!   `camera:fps=3,noise_mm=0.5,offset_s=0.2,drop=0.02,seed=7`, and [`render`], which
//!   samples a trajectory the way that instrument would: frames at its rate, Gaussian
//!   noise, an unknown clock offset, dropped frames, optional pixel quantization.
//!   Deterministic for a seed ([`SplitMix64`] with Box-Muller normals, no external RNG).
//! - [`MeasuredData`]: a table of `t_s` and any channels, with empty cells for missing
//!   values and irregular sampling, as `ipmc diagnose` reads it.
//!
//! Nothing here reads or writes files; the command-line tool does.

mod channel;
mod data;
mod error;
mod render;
mod rng;
mod spec;
mod trajectory;

pub use channel::Channel;
pub use data::{MeasuredData, Series};
pub use error::MeasureError;
pub use render::render;
pub use rng::SplitMix64;
pub use spec::{Instrument, MeasureSpec};
pub use trajectory::Trajectory;
