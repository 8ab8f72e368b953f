//! Calibration points from an image of the dot-grid sheet: `cols x rows` black dots at a
//! known pitch on white paper, laid flat in the tank at the LEDs' height. The dots are dark
//! blobs ([`crate::detect`] with [`Polarity::Dark`]); the four outermost are the corners
//! (extremes of `u + v` and `u - v`, so the sheet's rows should run roughly along the image
//! rows, within about 30 degrees); a homography from those corners to grid indices puts
//! every dot on its row and column, which holds while the lens distortion moves no dot by
//! more than a third of the pitch. World coordinates: the bottom-left dot in the image is
//! `origin_m`, x along the rows to the right, y up the image.

use super::camera::apply;
use super::dlt::dlt;
use super::fit::PointPair;
use crate::detect::{DetectConfig, Detector, Polarity};
use crate::{Frame, TrackError};

/// The printed sheet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSheet {
    /// Dots per row.
    pub cols: usize,
    /// Rows of dots.
    pub rows: usize,
    /// Centre-to-centre distance, m.
    pub pitch_m: f64,
    /// Tank position of the bottom-left dot, m.
    pub origin_m: [f64; 2],
}

/// Finds the sheet's dots in `frame` and pairs each with its tank position.
pub fn grid_points(frame: &Frame, sheet: &GridSheet) -> Result<Vec<PointPair>, TrackError> {
    let want = sheet.cols * sheet.rows;
    if sheet.cols < 2 || sheet.rows < 2 || !sheet.pitch_m.is_finite() || sheet.pitch_m <= 0.0 {
        return Err(TrackError::config(
            "grid",
            format!("{}x{} at {} m", sheet.cols, sheet.rows, sheet.pitch_m),
            "needs at least 2x2 dots and a positive pitch",
        ));
    }
    let cfg = DetectConfig {
        max_blobs: 4 * want + 16,
        max_area_px: frame.width * frame.height / 4,
        min_area_px: 4,
        ..DetectConfig::default()
    };
    let (_, mut blobs) = Detector::new(cfg).detect(frame, Polarity::Dark);
    // Keep the dots: blobs of the typical (median) size; grid lines, the tank's rim and
    // specks fall outside a factor of 3.
    let mut areas: Vec<usize> = blobs.iter().map(|b| b.area_px).collect();
    areas.sort_unstable();
    let median = areas.get(areas.len() / 2).copied().unwrap_or(0) as f64;
    blobs.retain(|b| (b.area_px as f64) > median / 3.0 && (b.area_px as f64) < median * 3.0);
    if blobs.len() != want {
        return Err(TrackError::calibration(
            format!(
                "found {} dot(s) of similar size in the grid image, expected {}x{} = {want}",
                blobs.len(),
                sheet.cols,
                sheet.rows
            ),
            "check --grid COLSxROWS, that the whole sheet is in view and evenly lit, or give --points",
        ));
    }
    let px: Vec<[f64; 2]> = blobs.iter().map(|b| b.centroid_px).collect();
    let pick = |f: &dyn Fn(&[f64; 2]) -> f64| {
        *px.iter()
            .max_by(|a, b| f(a).total_cmp(&f(b)))
            .expect("non-empty")
    };
    let tl = pick(&|p| -(p[0] + p[1]));
    let br = pick(&|p| p[0] + p[1]);
    let tr = pick(&|p| p[0] - p[1]);
    let bl = pick(&|p| p[1] - p[0]);
    let (c, r) = ((sheet.cols - 1) as f64, (sheet.rows - 1) as f64);
    // Grid index (i right, j up) of the corners.
    let to_index = dlt(&[tl, tr, br, bl], &[[0.0, r], [c, r], [c, 0.0], [0.0, 0.0]])?;
    let mut seen = vec![false; want];
    let mut pairs = Vec::with_capacity(want);
    for p in &px {
        let g = apply(&to_index, *p).unwrap_or([f64::NAN, f64::NAN]);
        let (i, j) = (g[0].round(), g[1].round());
        let off = (g[0] - i).abs().max((g[1] - j).abs());
        if !(0.0..=c).contains(&i) || !(0.0..=r).contains(&j) || off > 0.35 {
            return Err(TrackError::calibration(
                format!(
                    "the dot at ({:.1}, {:.1}) px does not fall on the grid (index {:.2}, {:.2})",
                    p[0], p[1], g[0], g[1]
                ),
                "turn the sheet so its rows run along the image rows, or give --points",
            ));
        }
        let k = j as usize * sheet.cols + i as usize;
        if std::mem::replace(&mut seen[k], true) {
            return Err(TrackError::calibration(
                format!("two dots fall on grid position ({i}, {j})"),
                "strong distortion or a wrong --grid: give --points",
            ));
        }
        pairs.push(PointPair {
            pixel: *p,
            world_m: [
                sheet.origin_m[0] + i * sheet.pitch_m,
                sheet.origin_m[1] + j * sheet.pitch_m,
            ],
        });
    }
    Ok(pairs)
}
