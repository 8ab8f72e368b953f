//! Camera calibration of the tank plane (seed ch 4.4-4.6: the grid sheet under the tank and
//! the camera above it).

mod camera;
mod dlt;
mod fit;
mod grid;

pub use camera::{apply, PlaneCamera, Radial};
pub use dlt::{check_geometry, dlt};
pub use fit::{calibrate, Calibration, DistortionModel, PointFile, PointPair, PointResidual};
pub use grid::{grid_points, GridSheet};
