//! Finding the LEDs' images: bright blobs with sub-pixel centroids.

mod blobs;

pub use blobs::{Blob, DetectConfig, Detector, FrameStats, Polarity};
