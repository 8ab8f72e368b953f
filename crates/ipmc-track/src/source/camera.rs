//! Live V4L2 capture through `linuxvideo` (pure Rust over the kernel's ioctls: no libv4l,
//! no bindgen). MJPEG is preferred (what UVC webcams stream at 640x480 and 30 frames/s),
//! YUYV is the fallback. Each frame is stamped when it is dequeued, on the tracker's clock.

use std::path::Path;
use std::time::Instant;

use linuxvideo::format::{PixFormat, PixelFormat};
use linuxvideo::{BufType, Device};

use crate::{Frame, TrackError};

/// An open, streaming camera.
pub struct Camera {
    stream: linuxvideo::stream::ReadStream,
    format: PixelFormat,
    width: usize,
    height: usize,
    device: String,
    t0: Instant,
}

impl std::fmt::Debug for Camera {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Camera({}, {}x{})", self.device, self.width, self.height)
    }
}

impl Camera {
    /// Opens `device` (`/dev/video0`) at `width x height` (the driver may pick the nearest).
    pub fn open(device: &Path, width: u32, height: u32) -> Result<Self, TrackError> {
        let name = device.display().to_string();
        let err = |e: std::io::Error| TrackError::Camera {
            device: name.clone(),
            reason: e.to_string(),
        };
        let dev = Device::open(device).map_err(err)?;
        let formats = dev
            .formats(BufType::VIDEO_CAPTURE)
            .map(|r| r.map(|f| f.pixel_format()))
            .collect::<std::io::Result<Vec<_>>>()
            .map_err(err)?;
        let format = [PixelFormat::MJPG, PixelFormat::JPEG, PixelFormat::YUYV]
            .into_iter()
            .find(|f| formats.contains(f))
            .ok_or_else(|| TrackError::Camera {
                device: name.clone(),
                reason: format!("offers none of MJPG, JPEG, YUYV (it offers {formats:?})"),
            })?;
        let capture = dev
            .video_capture(PixFormat::new(width, height, format))
            .map_err(err)?;
        let (w, h) = (
            capture.format().width() as usize,
            capture.format().height() as usize,
        );
        let stream = capture.into_stream().map_err(err)?;
        Ok(Camera {
            stream,
            format,
            width: w,
            height: h,
            device: name,
            t0: Instant::now(),
        })
    }

    /// The negotiated size, px.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Waits for the next frame; returns it with its time since opening, s.
    pub fn next_frame(&mut self) -> Result<(Frame, f64), TrackError> {
        let (format, w, h) = (self.format, self.width, self.height);
        let mut out = None;
        let dev = self.device.clone();
        self.stream
            .dequeue(|buf| {
                out = Some(if format == PixelFormat::YUYV {
                    Frame::from_yuyv(w, h, &buf)
                } else {
                    Frame::decode(&buf, &dev)
                });
                Ok(())
            })
            .map_err(|e| TrackError::Camera {
                device: dev.clone(),
                reason: e.to_string(),
            })?;
        let t = self.t0.elapsed().as_secs_f64();
        let frame = out.ok_or_else(|| TrackError::Camera {
            device: dev,
            reason: "no buffer dequeued".into(),
        })??;
        Ok((frame, t))
    }
}
