//! Tracking an IPMC vehicle from an overhead camera (seed ch 4.5-4.6, 6.4): the vehicle
//! carries two LEDs on its top, the camera films the tank from above over a grid sheet,
//! and the pose (head centre of mass and heading) closes the speed and heading loops of
//! ch 5-8 and makes every "real" record that `ipmc diagnose` and `ipmc identify` read.
//!
//! - [`calib`]: the tank plane's camera model, a homography plus radial distortion, from
//!   point pairs or an image of the dot-grid sheet (normalized DLT, then least squares);
//!   residuals per point in mm; collinear points refused.
//! - [`detect`]: bright blobs with a threshold relative to the frame, connected components
//!   and intensity-weighted sub-pixel centroids.
//! - [`pose`]: the LED pair chosen by spacing, brightness, size, colour and continuity;
//!   front/back by colour or by continuity and the direction of travel; a confidence; lost
//!   frames missing with the reason, never invented.
//! - [`source`]: MJPEG streams, frame times from names, an index or a rate; the V4L2 camera
//!   (feature `camera`, pure Rust).
//! - [`synth`]: rendered frames of a simulated run, for tests and benchmarks.
//! - [`overlay_svg`]: a frame with the detection drawn over it.
//!
//! Nothing here reads files or prints: the `ipmc track` verb does.

pub mod calib;
pub mod detect;
mod error;
mod frame;
mod overlay;
pub mod pose;
pub mod source;
pub mod synth;

pub use calib::{Calibration, PlaneCamera};
pub use error::TrackError;
pub use frame::Frame;
pub use overlay::overlay_svg;
pub use pose::{FrameResult, Missing, Pose, Tracker, TrackerConfig};
