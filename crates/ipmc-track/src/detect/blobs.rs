//! Bright-blob detection: a threshold relative to the frame, connected components, and
//! intensity-weighted sub-pixel centroids.
//!
//! The brightness of a pixel is its largest colour channel (a saturated red LED is as bright
//! as a white one). The frame's background level and noise come from the histogram: the
//! median and 1.4826 times the median absolute deviation. A component starts at a seed
//! pixel above `background + max(fraction (peak - background), min_sigma sigma)` and grows
//! (8-connected) over pixels above the lower grow level, so the blur tails of a spot count
//! in its centroid. Each pixel weighs `value - grow level`, which is zero at the component's
//! edge: the truncation of the tails then biases the centroid least (the thresholded centre
//! of gravity). Labels are generation-stamped, so no buffer is cleared between frames.

use serde::{Deserialize, Serialize};

/// Settings of the blob detector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectConfig {
    /// Seed level as a fraction of the frame's peak contrast above the background. Default 0.5.
    pub threshold_fraction: f64,
    /// Seed level at least this many noise sigmas above the background. Default 8.
    pub min_sigma: f64,
    /// Grow level as a fraction of the frame's peak contrast. Default 0.12.
    pub grow_fraction: f64,
    /// Grow level at least this many noise sigmas above the background. Default 4.
    pub grow_sigma: f64,
    /// A frame whose brightest pixel is less than this many levels (of 255) above the
    /// background has no LED in it. Default 40.
    pub min_contrast: f64,
    /// Smallest blob, px. Default 2.
    pub min_area_px: usize,
    /// Largest blob, px; larger ones are glare (a lamp on the water). Default 1500.
    pub max_area_px: usize,
    /// Most blobs reported per frame (the brightest first). Default 32.
    pub max_blobs: usize,
}

impl Default for DetectConfig {
    fn default() -> Self {
        DetectConfig {
            threshold_fraction: 0.5,
            min_sigma: 8.0,
            grow_fraction: 0.12,
            grow_sigma: 4.0,
            min_contrast: 40.0,
            min_area_px: 2,
            max_area_px: 1500,
            max_blobs: 32,
        }
    }
}

/// One connected bright region.
#[derive(Debug, Clone, PartialEq)]
pub struct Blob {
    /// Intensity-weighted centroid, px (pixel centres at integer + 0.5).
    pub centroid_px: [f64; 2],
    /// Pixels in the component.
    pub area_px: usize,
    /// Brightest value above the background, levels.
    pub peak: f64,
    /// Sum of the weights (brightness above the grow level), levels * px.
    pub flux: f64,
    /// Weighted mean chromaticity `(r, g, b) / (r + g + b)` of the light above the frame's
    /// background colour (the water's tint does not colour the LED).
    pub chroma: [f64; 3],
    /// Bounding box `[x0, y0, x1, y1]`, px, inclusive.
    pub bbox: [usize; 4],
    /// Larger than `max_area_px`: glare, never an LED.
    pub glare: bool,
}

/// The frame-level levels behind the thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameStats {
    /// Median brightness, levels.
    pub background: f64,
    /// Robust noise standard deviation, levels.
    pub sigma: f64,
    /// Brightest pixel, levels.
    pub peak: f64,
    /// Seed level, levels.
    pub seed_level: f64,
    /// Grow level, levels.
    pub grow_level: f64,
}

/// A reusable detector (keeps its buffers between frames).
#[derive(Debug, Clone)]
pub struct Detector {
    cfg: DetectConfig,
    value: Vec<u8>,
    stamp: Vec<u32>,
    generation: u32,
    stack: Vec<u32>,
}

/// Which pixels are "bright": LEDs (largest channel) or dark marks on paper (inverted
/// smallest channel), for the grid sheet's dots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Polarity {
    /// Bright spots on a darker background.
    Bright,
    /// Dark marks on a lighter background.
    Dark,
}

impl Detector {
    /// A detector with `cfg`.
    pub fn new(cfg: DetectConfig) -> Self {
        Detector {
            cfg,
            value: Vec::new(),
            stamp: Vec::new(),
            generation: 0,
            stack: Vec::new(),
        }
    }

    /// The settings.
    pub fn config(&self) -> &DetectConfig {
        &self.cfg
    }

    /// Blobs of `frame`, the brightest first, and the frame's levels.
    pub fn detect(&mut self, frame: &crate::Frame, polarity: Polarity) -> (FrameStats, Vec<Blob>) {
        let (w, h) = (frame.width, frame.height);
        let n = w * h;
        self.value.resize(n, 0);
        if self.stamp.len() != n {
            self.stamp = vec![0; n];
            self.generation = 0;
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.generation = 1;
        }
        let mut peak = 0u8;
        for (v, px) in self.value.iter_mut().zip(frame.rgb.chunks_exact(3)) {
            let b = match polarity {
                Polarity::Bright => px[0].max(px[1]).max(px[2]),
                Polarity::Dark => 255 - px[0].min(px[1]).min(px[2]),
            };
            *v = b;
            peak = peak.max(b);
        }
        // The levels from every 4th pixel (a 640x480 frame: 76 800 samples, plenty for a
        // median); the peak above from all of them, so a small LED is never missed.
        let mut hist = [0u32; 256];
        let mut chan = [[0u32; 256]; 3];
        let mut samples = 0usize;
        for (v, px) in self.value.iter().zip(frame.rgb.chunks_exact(3)).step_by(4) {
            hist[*v as usize] += 1;
            for c in 0..3 {
                chan[c][px[c] as usize] += 1;
            }
            samples += 1;
        }
        let n_all = n;
        let n = samples;
        let background = percentile(&hist, n, 0.5);
        let background_rgb = [0, 1, 2].map(|c| percentile(&chan[c], n, 0.5));
        let mut dev = [0u32; 256];
        for (v, &c) in hist.iter().enumerate() {
            dev[(v as f64 - background).abs().min(255.0) as usize] += c;
        }
        let sigma = (1.4826 * percentile(&dev, n, 0.5)).max(0.5);
        let contrast = peak as f64 - background;
        let seed_level =
            background + (self.cfg.threshold_fraction * contrast).max(self.cfg.min_sigma * sigma);
        let grow_level =
            background + (self.cfg.grow_fraction * contrast).max(self.cfg.grow_sigma * sigma);
        let grow_level = grow_level.min(seed_level);
        let stats = FrameStats {
            background,
            sigma,
            peak: peak as f64,
            seed_level,
            grow_level,
        };
        let mut blobs = Vec::new();
        if contrast < self.cfg.min_contrast || seed_level > 255.0 {
            return (stats, blobs);
        }
        let seed = seed_level.ceil().min(255.0) as u8;
        let grow = grow_level.floor().max(0.0) as u8;
        let g = self.generation;
        for start in 0..n_all {
            if self.value[start] < seed || self.stamp[start] == g {
                continue;
            }
            let blob = self.flood(frame, start, grow, background, background_rgb);
            if blob.area_px >= self.cfg.min_area_px {
                blobs.push(blob);
            }
        }
        blobs.sort_by(|a, b| b.peak.total_cmp(&a.peak).then(b.flux.total_cmp(&a.flux)));
        blobs.truncate(self.cfg.max_blobs);
        (stats, blobs)
    }

    fn flood(
        &mut self,
        frame: &crate::Frame,
        start: usize,
        grow: u8,
        background: f64,
        background_rgb: [f64; 3],
    ) -> Blob {
        let (w, h) = (frame.width, frame.height);
        let g = self.generation;
        self.stack.clear();
        self.stack.push(start as u32);
        self.stamp[start] = g;
        let (mut sw, mut sx, mut sy) = (0.0f64, 0.0f64, 0.0f64);
        let mut rgb = [0.0f64; 3];
        let (mut area, mut top) = (0usize, 0u8);
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        let grow_f = grow as f64;
        while let Some(i) = self.stack.pop() {
            let i = i as usize;
            let (x, y) = (i % w, i / w);
            let v = self.value[i];
            let wgt = (v as f64 - grow_f).max(0.0);
            sw += wgt;
            sx += wgt * (x as f64 + 0.5);
            sy += wgt * (y as f64 + 0.5);
            for c in 0..3 {
                rgb[c] += wgt * (frame.rgb[3 * i + c] as f64 - background_rgb[c]).max(0.0);
            }
            area += 1;
            top = top.max(v);
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
            let (xa, xb) = (x.saturating_sub(1), (x + 1).min(w - 1));
            let (ya, yb) = (y.saturating_sub(1), (y + 1).min(h - 1));
            for yy in ya..=yb {
                let row = yy * w;
                for xx in xa..=xb {
                    let j = row + xx;
                    if self.stamp[j] != g && self.value[j] > grow {
                        self.stamp[j] = g;
                        self.stack.push(j as u32);
                    }
                }
            }
        }
        let sum = (rgb[0] + rgb[1] + rgb[2]).max(1e-9);
        let centroid_px = if sw > 0.0 {
            [sx / sw, sy / sw]
        } else {
            [(x0 + x1) as f64 / 2.0 + 0.5, (y0 + y1) as f64 / 2.0 + 0.5]
        };
        Blob {
            centroid_px,
            area_px: area,
            peak: top as f64 - background,
            flux: sw,
            chroma: [rgb[0] / sum, rgb[1] / sum, rgb[2] / sum],
            bbox: [x0, y0, x1, y1],
            glare: area > self.cfg.max_area_px,
        }
    }
}

/// The `q` quantile of a 256-bin histogram of `n` values.
fn percentile(hist: &[u32; 256], n: usize, q: f64) -> f64 {
    let target = (q * n as f64).ceil().max(1.0) as u64;
    let mut acc = 0u64;
    for (v, &c) in hist.iter().enumerate() {
        acc += c as u64;
        if acc >= target {
            return v as f64;
        }
    }
    255.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Frame;

    fn spot(f: &mut Frame, cx: f64, cy: f64, sigma: f64, amp: f64, rgb: [f64; 3]) {
        for y in 0..f.height {
            for x in 0..f.width {
                let d2 = (x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2);
                let a = amp * (-d2 / (2.0 * sigma * sigma)).exp();
                for c in 0..3 {
                    let i = 3 * (y * f.width + x) + c;
                    f.rgb[i] = (f.rgb[i] as f64 + a * rgb[c]).min(255.0) as u8;
                }
            }
        }
    }

    #[test]
    fn sub_pixel_centroids_of_two_spots() {
        let mut f = Frame::from_rgb(120, 80, vec![60; 3 * 120 * 80]).unwrap();
        spot(&mut f, 30.37, 40.81, 1.6, 190.0, [1.0, 0.2, 0.2]);
        spot(&mut f, 71.12, 22.45, 1.6, 150.0, [0.2, 1.0, 0.3]);
        let mut d = Detector::new(DetectConfig::default());
        let (stats, blobs) = d.detect(&f, Polarity::Bright);
        assert_eq!(stats.background, 60.0);
        assert_eq!(blobs.len(), 2, "{blobs:?}");
        let a = &blobs[0];
        assert!((a.centroid_px[0] - 30.37).abs() < 0.05 && (a.centroid_px[1] - 40.81).abs() < 0.05);
        assert!(a.chroma[0] > 0.45, "red spot {:?}", a.chroma);
        let b = &blobs[1];
        assert!((b.centroid_px[0] - 71.12).abs() < 0.05 && (b.centroid_px[1] - 22.45).abs() < 0.05);
        assert!(b.chroma[1] > 0.45, "green spot {:?}", b.chroma);
        // A second frame reuses the buffers and gives the same answer.
        let (_, again) = d.detect(&f, Polarity::Bright);
        assert_eq!(again, blobs);
    }

    #[test]
    fn a_flat_frame_has_no_blobs() {
        let f = Frame::from_rgb(64, 48, vec![90; 3 * 64 * 48]).unwrap();
        let (_, blobs) = Detector::new(DetectConfig::default()).detect(&f, Polarity::Bright);
        assert!(blobs.is_empty());
    }
}
