//! The errors of the tracker, with the frame, point or field they concern and the fix.

use thiserror::Error;

/// Everything that can go wrong in `ipmc-track`.
#[derive(Debug, Error)]
pub enum TrackError {
    /// A frame could not be decoded (truncated file, unknown format).
    #[error("frame {frame}: cannot decode the image: {reason}")]
    Decode {
        /// Which frame (file name or stream index).
        frame: String,
        /// What the decoder said.
        reason: String,
    },
    /// A frame has a size that does not fit the calibration or is empty.
    #[error("frame {frame}: {reason}")]
    FrameSize {
        /// Which frame.
        frame: String,
        /// What is wrong with the size.
        reason: String,
    },
    /// A calibration could not be computed from the points given.
    #[error("calibration: {reason}; {fix}")]
    Calibration {
        /// What is wrong.
        reason: String,
        /// What to do about it.
        fix: String,
    },
    /// A configuration value is out of its range.
    #[error("`{field}` = {value}: {reason}")]
    Config {
        /// The field's name as it is written in the file or on the command line.
        field: String,
        /// The offending value.
        value: String,
        /// The allowed range and why.
        reason: String,
    },
    /// A timestamp could not be found or parsed.
    #[error("frame {frame}: no time: {reason}")]
    Time {
        /// Which frame.
        frame: String,
        /// What is missing.
        reason: String,
    },
    /// The camera (V4L2) failed.
    #[error("camera {device}: {reason}")]
    Camera {
        /// The device path.
        device: String,
        /// What the driver said.
        reason: String,
    },
    /// An I/O error of a stream the caller handed in (MJPEG over a pipe or socket).
    #[error("{what}: {source}")]
    Io {
        /// Which stream.
        what: String,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl TrackError {
    pub(crate) fn calibration(reason: impl Into<String>, fix: impl Into<String>) -> Self {
        TrackError::Calibration {
            reason: reason.into(),
            fix: fix.into(),
        }
    }

    pub(crate) fn config(
        field: impl Into<String>,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        TrackError::Config {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}
