//! The camera model of the tank plane: a plane homography `p_u ~ H [x, y, 1]` from the tank
//! frame (m) to undistorted pixels, followed by radial lens distortion about the image
//! centre, `p_d = c + (p_u - c) (1 + k1 r^2 + k2 r^4)` with `r = |p_u - c| / s` and `s` the
//! half diagonal of the image. The seed's rig (ch 4.5, fig 4.19) films the grid sheet from
//! above; a homography holds for any camera pose as long as the tracked points lie in the
//! plane of the calibration points (the LEDs' height: see docs/track.md).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Radial distortion about the image centre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Radial {
    /// Distortion centre, px. Default: the image centre.
    pub centre_px: [f64; 2],
    /// Radius normalization `s`, px (the half diagonal).
    pub scale_px: f64,
    /// Second-order coefficient (barrel < 0). Default 0.
    pub k1: f64,
    /// Fourth-order coefficient. Default 0.
    pub k2: f64,
}

impl Radial {
    /// No distortion for an image of `width x height` px.
    pub fn none(width: usize, height: usize) -> Self {
        Radial {
            centre_px: [width as f64 / 2.0, height as f64 / 2.0],
            scale_px: 0.5 * ((width * width + height * height) as f64).sqrt(),
            k1: 0.0,
            k2: 0.0,
        }
    }

    fn factor(&self, r2: f64) -> f64 {
        1.0 + self.k1 * r2 + self.k2 * r2 * r2
    }

    /// Undistorted -> distorted pixel.
    pub fn distort(&self, p: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (p[0] - self.centre_px[0], p[1] - self.centre_px[1]);
        let r2 = (dx * dx + dy * dy) / (self.scale_px * self.scale_px);
        let f = self.factor(r2);
        [self.centre_px[0] + dx * f, self.centre_px[1] + dy * f]
    }

    /// Distorted -> undistorted pixel, by fixed-point iteration on the radius (converges for
    /// the mild distortion of a lab camera, `|k1| < 0.3`).
    pub fn undistort(&self, p: [f64; 2]) -> [f64; 2] {
        if self.k1 == 0.0 && self.k2 == 0.0 {
            return p;
        }
        let (dx, dy) = (p[0] - self.centre_px[0], p[1] - self.centre_px[1]);
        let s2 = self.scale_px * self.scale_px;
        let (mut ux, mut uy) = (dx, dy);
        for _ in 0..20 {
            let f = self.factor((ux * ux + uy * uy) / s2);
            let (nx, ny) = (dx / f, dy / f);
            let done = (nx - ux).abs() + (ny - uy).abs() < 1e-9;
            ux = nx;
            uy = ny;
            if done {
                break;
            }
        }
        [self.centre_px[0] + ux, self.centre_px[1] + uy]
    }
}

/// Tank plane (m) <-> image (px).
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneCamera {
    /// World (m) -> undistorted pixel homography.
    pub h: Matrix3<f64>,
    /// Its inverse.
    pub h_inv: Matrix3<f64>,
    /// The lens distortion.
    pub radial: Radial,
}

impl PlaneCamera {
    /// A camera from a homography (must be invertible) and a distortion.
    pub fn new(h: Matrix3<f64>, radial: Radial) -> Option<Self> {
        let h_inv = h.try_inverse()?;
        Some(PlaneCamera { h, h_inv, radial })
    }

    /// Tank point (m) -> distorted pixel; `None` behind the camera's horizon.
    pub fn world_to_pixel(&self, w: [f64; 2]) -> Option<[f64; 2]> {
        apply(&self.h, w).map(|p| self.radial.distort(p))
    }

    /// Distorted pixel -> tank point (m).
    pub fn pixel_to_world(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        apply(&self.h_inv, self.radial.undistort(p))
    }

    /// Local scale at a tank point: mm in the tank per pixel (geometric mean of the axes).
    pub fn mm_per_px(&self, w: [f64; 2]) -> Option<f64> {
        let d = 1e-3;
        let p0 = self.world_to_pixel(w)?;
        let px = self.world_to_pixel([w[0] + d, w[1]])?;
        let py = self.world_to_pixel([w[0], w[1] + d])?;
        let a = ((px[0] - p0[0]) * (py[1] - p0[1]) - (px[1] - p0[1]) * (py[0] - p0[0])).abs();
        (a > 0.0).then(|| 1.0 / a.sqrt())
    }
}

/// `H [x, y, 1]` dehomogenized; `None` at the line at infinity.
pub fn apply(h: &Matrix3<f64>, p: [f64; 2]) -> Option<[f64; 2]> {
    let v = h * Vector3::new(p[0], p[1], 1.0);
    (v.z.abs() > 1e-12).then(|| [v.x / v.z, v.y / v.z])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undistort_inverts_distort() {
        let r = Radial {
            k1: -0.12,
            k2: 0.03,
            ..Radial::none(640, 480)
        };
        for p in [[0.0, 0.0], [640.0, 480.0], [100.0, 400.0], [320.0, 240.0]] {
            let q = r.undistort(r.distort(p));
            assert!((q[0] - p[0]).abs() < 1e-6 && (q[1] - p[1]).abs() < 1e-6);
        }
    }
}
