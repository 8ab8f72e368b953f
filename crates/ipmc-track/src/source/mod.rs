//! Frame sources: the pieces that need no file access (MJPEG splitting over any reader,
//! frame times from names or an index), and the live V4L2 camera (feature `camera`).

#[cfg(all(feature = "camera", target_os = "linux"))]
mod camera;
mod mjpeg;
mod timing;

#[cfg(all(feature = "camera", target_os = "linux"))]
pub use camera::Camera;
pub use mjpeg::MjpegSplitter;
pub use timing::{frame_times, number_in_name, Timing};
