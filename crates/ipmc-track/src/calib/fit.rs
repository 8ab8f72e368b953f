//! Calibration of the tank plane: the normalized DLT ([`super::dlt`]) as the start, then a
//! Levenberg-Marquardt refinement of the reprojection error in pixels over the homography
//! (in normalized coordinates, so all parameters are of order 1) and, optionally, the radial
//! distortion `k1` (`k2`). The result carries each point's residual in the tank, mm: the
//! observed pixel mapped back to the plane minus the point's known position.

use ipmc_fit::{levenberg_marquardt, LmOptions, Param};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

use super::camera::{apply, PlaneCamera, Radial};
use super::dlt::{dlt, normalizing_transform};
use crate::TrackError;

/// One calibration point: where it is in the image and in the tank.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointPair {
    /// Image position, px (x right, y down, from the top-left pixel's corner).
    pub pixel: [f64; 2],
    /// Tank-frame position, m.
    pub world_m: [f64; 2],
}

/// A calibration points file (`ipmc track calibrate --points FILE.yaml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointFile {
    /// Image width, px.
    pub image_width_px: usize,
    /// Image height, px.
    pub image_height_px: usize,
    /// At least 4 pairs, not all on one line.
    pub points: Vec<PointPair>,
}

/// Which lens distortion to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DistortionModel {
    /// A pure homography.
    None,
    /// Radial `k1`.
    K1,
    /// Radial `k1` and `k2`.
    K1K2,
}

impl DistortionModel {
    fn count(self) -> usize {
        match self {
            DistortionModel::None => 0,
            DistortionModel::K1 => 1,
            DistortionModel::K1K2 => 2,
        }
    }
}

/// A calibration point's residual after the fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointResidual {
    /// Image position, px.
    pub pixel: [f64; 2],
    /// Known tank position, m.
    pub world_m: [f64; 2],
    /// Distance between the known position and the pixel mapped to the tank, mm.
    pub error_mm: f64,
}

/// The calibration file the tracker reads (`calib.yaml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Image width the calibration was made for, px.
    pub image_width_px: usize,
    /// Image height, px.
    pub image_height_px: usize,
    /// Tank (m) -> undistorted pixel homography, rows.
    pub homography: [[f64; 3]; 3],
    /// Lens distortion.
    pub distortion: Radial,
    /// Root-mean-square residual over the points, mm.
    pub rms_error_mm: f64,
    /// Largest residual, mm.
    pub max_error_mm: f64,
    /// Every point with its residual.
    pub points: Vec<PointResidual>,
}

impl Calibration {
    /// The camera model, checked to be invertible.
    pub fn camera(&self) -> Result<PlaneCamera, TrackError> {
        let h = Matrix3::from_fn(|r, c| self.homography[r][c]);
        if !h.iter().all(|v| v.is_finite()) {
            return Err(TrackError::config(
                "homography",
                "non-finite",
                "recalibrate",
            ));
        }
        PlaneCamera::new(h, self.distortion).ok_or_else(|| {
            TrackError::config("homography", "singular", "the matrix must be invertible")
        })
    }

    /// Checks that a frame has the calibrated size.
    pub fn check_size(&self, width: usize, height: usize, frame: &str) -> Result<(), TrackError> {
        if (width, height) != (self.image_width_px, self.image_height_px) {
            return Err(TrackError::FrameSize {
                frame: frame.to_string(),
                reason: format!(
                    "{width}x{height} px, but the calibration is for {}x{} px (recalibrate at this resolution)",
                    self.image_width_px, self.image_height_px
                ),
            });
        }
        Ok(())
    }
}

/// Fits the plane camera to the pairs.
pub fn calibrate(
    pairs: &[PointPair],
    width: usize,
    height: usize,
    model: DistortionModel,
) -> Result<Calibration, TrackError> {
    let world: Vec<[f64; 2]> = pairs.iter().map(|p| p.world_m).collect();
    let pixel: Vec<[f64; 2]> = pairs.iter().map(|p| p.pixel).collect();
    if pairs
        .iter()
        .any(|p| !(p.pixel.iter().chain(&p.world_m)).all(|v| v.is_finite()))
    {
        return Err(TrackError::calibration(
            "a point has a non-finite coordinate",
            "give every point as numbers",
        ));
    }
    let h0 = dlt(&world, &pixel)?;
    let nk = model.count();
    let n_params = 8 + nk;
    if nk > 0 && 2 * pairs.len() < n_params + 1 {
        return Err(TrackError::calibration(
            format!(
                "{} points for {n_params} parameters (homography + {nk} distortion)",
                pairs.len()
            ),
            format!(
                "give at least {} points, or fit without distortion",
                n_params.div_ceil(2) + 1
            ),
        ));
    }
    // Normalized coordinates: H = Tp^-1 Hn Tw, with Hn's entries of order 1.
    let tw = normalizing_transform(&world);
    let tp = normalizing_transform(&pixel);
    let tp_inv = tp.try_inverse().expect("similarity");
    let tw_inv = tw.try_inverse().expect("similarity");
    let mut hn = tp * h0 * tw_inv;
    hn /= hn.norm();
    // Hold the largest entry fixed (the homography's scale); fit the other 8.
    let (fixed, _) =
        hn.iter().enumerate().fold(
            (0, 0.0),
            |(bi, bv), (i, v)| {
                if v.abs() > bv {
                    (i, v.abs())
                } else {
                    (bi, bv)
                }
            },
        );
    let free: Vec<usize> = (0..9).filter(|&i| i != fixed).collect();
    let mut params: Vec<Param> = free
        .iter()
        .map(|&i| Param::free(format!("h{i}"), hn[i]))
        .collect();
    if nk >= 1 {
        params.push(Param::free("k1", 0.0).with_scale(0.1));
    }
    if nk >= 2 {
        params.push(Param::free("k2", 0.0).with_scale(0.1));
    }
    let base = Radial::none(width, height);
    let build = |x: &[f64]| -> (Matrix3<f64>, Radial) {
        let mut m = hn;
        for (k, &i) in free.iter().enumerate() {
            m[i] = x[k];
        }
        let mut r = base;
        if nk >= 1 {
            r.k1 = x[8];
        }
        if nk >= 2 {
            r.k2 = x[9];
        }
        (tp_inv * m * tw, r)
    };
    // Exactly determined (4 points, no distortion): the DLT already fits exactly.
    let (h, radial) = if 2 * pairs.len() <= n_params {
        (h0, base)
    } else {
        let fit = levenberg_marquardt(&params, 2 * pairs.len(), &LmOptions::default(), |x, res| {
            let (h, r) = build(x);
            for (k, p) in pairs.iter().enumerate() {
                let q = apply(&h, p.world_m).map(|u| r.distort(u));
                let q = q.unwrap_or([f64::NAN, f64::NAN]);
                res[2 * k] = q[0] - p.pixel[0];
                res[2 * k + 1] = q[1] - p.pixel[1];
            }
            Ok::<(), std::convert::Infallible>(())
        });
        match fit {
            Ok(rep) => build(&rep.values),
            Err(e) => {
                return Err(TrackError::calibration(
                    format!("the refinement failed: {e}"),
                    "fit without distortion, or add points towards the image corners",
                ))
            }
        }
    };
    let h = h / h[(2, 2)];
    let camera = PlaneCamera::new(h, radial).ok_or_else(|| {
        TrackError::calibration("the fitted homography is singular", "check the points")
    })?;
    let mut points = Vec::with_capacity(pairs.len());
    for p in pairs {
        let w = camera.pixel_to_world(p.pixel).ok_or_else(|| {
            TrackError::calibration(
                format!("pixel {:?} maps to infinity", p.pixel),
                "the point is beyond the plane's horizon: check its pairing",
            )
        })?;
        let error_mm = 1e3 * ((w[0] - p.world_m[0]).powi(2) + (w[1] - p.world_m[1]).powi(2)).sqrt();
        points.push(PointResidual {
            pixel: p.pixel,
            world_m: p.world_m,
            error_mm,
        });
    }
    let n = points.len() as f64;
    let rms_error_mm = (points.iter().map(|p| p.error_mm.powi(2)).sum::<f64>() / n).sqrt();
    let max_error_mm = points.iter().map(|p| p.error_mm).fold(0.0, f64::max);
    let mut homography = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            homography[r][c] = h[(r, c)];
        }
    }
    Ok(Calibration {
        image_width_px: width,
        image_height_px: height,
        homography,
        distortion: radial,
        rms_error_mm,
        max_error_mm,
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth() -> PlaneCamera {
        let h = Matrix3::new(380.0, 15.0, 40.0, -8.0, -385.0, 440.0, 0.02, -0.03, 1.0);
        let r = Radial {
            k1: -0.08,
            ..Radial::none(640, 480)
        };
        PlaneCamera::new(h, r).unwrap()
    }

    fn grid(cam: &PlaneCamera, noise_px: f64) -> Vec<PointPair> {
        let mut out = Vec::new();
        let mut s = 12345u64;
        for i in 0..9 {
            for j in 0..7 {
                let w = [0.05 + 0.18 * i as f64, 0.05 + 0.16 * j as f64];
                let mut p = cam.world_to_pixel(w).unwrap();
                for c in &mut p {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    *c += noise_px * (((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5) * 2.0;
                }
                out.push(PointPair {
                    pixel: p,
                    world_m: w,
                });
            }
        }
        out
    }

    #[test]
    fn distortion_fit_recovers_k1_and_the_mapping() {
        let cam = truth();
        let pairs = grid(&cam, 0.0);
        let c = calibrate(&pairs, 640, 480, DistortionModel::K1).unwrap();
        assert!((c.distortion.k1 + 0.08).abs() < 1e-6, "{}", c.distortion.k1);
        assert!(c.max_error_mm < 1e-4, "{}", c.max_error_mm);
        // Without the distortion term the same points leave millimetres of residual.
        let c0 = calibrate(&pairs, 640, 480, DistortionModel::None).unwrap();
        assert!(c0.max_error_mm > 1.0, "{}", c0.max_error_mm);
    }

    #[test]
    fn noisy_points_give_residuals_of_the_noise_size() {
        // 0.3 px uniform noise at ~2.6 mm/px: residuals of a fraction of a millimetre.
        let cam = truth();
        let c = calibrate(&grid(&cam, 0.3), 640, 480, DistortionModel::K1).unwrap();
        assert!(
            c.rms_error_mm < 0.8 && c.rms_error_mm > 0.05,
            "{}",
            c.rms_error_mm
        );
        let fitted = c.camera().unwrap();
        let w = fitted.pixel_to_world([320.0, 240.0]).unwrap();
        let t = cam.pixel_to_world([320.0, 240.0]).unwrap();
        assert!(((w[0] - t[0]).hypot(w[1] - t[1])) < 0.5e-3);
    }

    #[test]
    fn too_few_points_for_distortion_are_refused() {
        let g = grid(&truth(), 0.0);
        let pairs = [g[0], g[6], g[56], g[62]];
        let e = calibrate(&pairs, 640, 480, DistortionModel::K1K2).unwrap_err();
        assert!(e.to_string().contains("points for 10 parameters"), "{e}");
        assert!(calibrate(&pairs, 640, 480, DistortionModel::None).is_ok());
    }
}
