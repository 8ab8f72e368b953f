//! An RGB8 frame, row-major, and its conversions to and from PNG/JPEG bytes.
//!
//! The tracker works on 8-bit RGB because that is what MJPEG webcams and the seed's
//! camera deliver; colour is one of the cues that tell the front LED from the rear one.

use crate::TrackError;

/// One camera frame: `width * height` pixels of `[r, g, b]`, row by row from the top left.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Width, px.
    pub width: usize,
    /// Height, px.
    pub height: usize,
    /// `3 * width * height` bytes.
    pub rgb: Vec<u8>,
}

impl Frame {
    /// A black frame.
    pub fn black(width: usize, height: usize) -> Self {
        Frame {
            width,
            height,
            rgb: vec![0; 3 * width * height],
        }
    }

    /// Wraps RGB bytes, checking the length.
    pub fn from_rgb(width: usize, height: usize, rgb: Vec<u8>) -> Result<Self, TrackError> {
        if width == 0 || height == 0 || rgb.len() != 3 * width * height {
            return Err(TrackError::FrameSize {
                frame: "(raw)".into(),
                reason: format!(
                    "{} bytes for {width}x{height} RGB (expected {})",
                    rgb.len(),
                    3 * width * height
                ),
            });
        }
        Ok(Frame { width, height, rgb })
    }

    /// Converts packed YUYV 4:2:2 (the other format every UVC webcam offers) to RGB.
    pub fn from_yuyv(width: usize, height: usize, yuyv: &[u8]) -> Result<Self, TrackError> {
        if !width.is_multiple_of(2) || yuyv.len() < 2 * width * height {
            return Err(TrackError::FrameSize {
                frame: "(yuyv)".into(),
                reason: format!("{} bytes for {width}x{height} YUYV", yuyv.len()),
            });
        }
        let mut rgb = Vec::with_capacity(3 * width * height);
        for q in yuyv[..2 * width * height].chunks_exact(4) {
            let (u, v) = (q[1] as f32 - 128.0, q[3] as f32 - 128.0);
            for y in [q[0], q[2]] {
                // BT.601 limited range.
                let c = 1.164 * (y as f32 - 16.0);
                rgb.push((c + 1.596 * v).clamp(0.0, 255.0) as u8);
                rgb.push((c - 0.392 * u - 0.813 * v).clamp(0.0, 255.0) as u8);
                rgb.push((c + 2.017 * u).clamp(0.0, 255.0) as u8);
            }
        }
        Ok(Frame { width, height, rgb })
    }

    /// Decodes PNG or JPEG bytes (the format is sniffed from the content). `name` is only
    /// used in the error.
    pub fn decode(bytes: &[u8], name: &str) -> Result<Self, TrackError> {
        let img = image::load_from_memory(bytes).map_err(|e| TrackError::Decode {
            frame: name.to_string(),
            reason: e.to_string(),
        })?;
        let rgb = img.into_rgb8();
        let (w, h) = (rgb.width() as usize, rgb.height() as usize);
        Ok(Frame {
            width: w,
            height: h,
            rgb: rgb.into_raw(),
        })
    }

    /// Encodes the frame as PNG (lossless, for rendered test frames and overlays).
    pub fn to_png(&self) -> Vec<u8> {
        self.encode(image::ImageFormat::Png)
    }

    /// Encodes the frame as JPEG at quality 90 (for MJPEG streams).
    pub fn to_jpeg(&self) -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        let enc = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 90);
        let img = self.as_image();
        // Encoding into memory cannot fail for a well-formed RGB buffer.
        img.write_with_encoder(enc)
            .expect("JPEG encoding into memory");
        out.into_inner()
    }

    fn encode(&self, format: image::ImageFormat) -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        self.as_image()
            .write_to(&mut out, format)
            .expect("encoding into memory");
        out.into_inner()
    }

    fn as_image(&self) -> image::RgbImage {
        image::RgbImage::from_raw(self.width as u32, self.height as u32, self.rgb.clone())
            .expect("the buffer length is checked on construction")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_is_lossless_and_garbage_is_a_decode_error() {
        let mut f = Frame::black(7, 5);
        f.rgb[3 * (2 * 7 + 3)] = 200;
        let back = Frame::decode(&f.to_png(), "a.png").unwrap();
        assert_eq!(back, f);
        let e = Frame::decode(b"not an image", "frame_0007.png").unwrap_err();
        assert!(e.to_string().contains("frame_0007.png"), "{e}");
        assert!(Frame::from_rgb(2, 2, vec![0; 11]).is_err());
    }

    #[test]
    fn yuyv_grey_stays_grey() {
        let f = Frame::from_yuyv(2, 1, &[126, 128, 126, 128]).unwrap();
        assert!(
            f.rgb.iter().all(|&c| (c as i32 - 128).abs() <= 1),
            "{:?}",
            f.rgb
        );
    }
}
