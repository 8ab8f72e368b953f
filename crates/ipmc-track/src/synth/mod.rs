//! Synthetic camera frames of a simulated run, for tests and benchmarks without a camera.

mod camera;
mod render;

pub use camera::CameraRig;
pub use render::{Led, Renderer, Scene};
