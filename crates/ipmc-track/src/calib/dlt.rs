//! The normalized direct linear transform (Hartley and Zisserman, alg. 4.2): each pair
//! `w_i -> p_i` gives two rows of `A h = 0`; both point sets are first moved to their
//! centroid and scaled to a mean distance of sqrt(2), which makes the SVD well conditioned
//! whatever the units (metres against hundreds of pixels). Collinear or repeated points
//! leave the system without a unique solution: they are refused with the reason.

use nalgebra::{DMatrix, Matrix3};

use crate::TrackError;

/// The similarity `T` that centres `pts` and scales their mean distance to sqrt(2).
pub fn normalizing_transform(pts: &[[f64; 2]]) -> Matrix3<f64> {
    let n = pts.len() as f64;
    let (cx, cy) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p[0] / n, b + p[1] / n));
    let mean_d = pts
        .iter()
        .map(|p| ((p[0] - cx).powi(2) + (p[1] - cy).powi(2)).sqrt())
        .sum::<f64>()
        / n;
    let s = if mean_d > 0.0 {
        std::f64::consts::SQRT_2 / mean_d
    } else {
        1.0
    };
    Matrix3::new(s, 0.0, -s * cx, 0.0, s, -s * cy, 0.0, 0.0, 1.0)
}

/// The spread of a point set: the ratio of its smaller to its larger principal standard
/// deviation (0 for collinear points, 1 for an isotropic cloud), and the larger one.
pub fn spread(pts: &[[f64; 2]]) -> (f64, f64) {
    let n = pts.len() as f64;
    let (cx, cy) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p[0] / n, b + p[1] / n));
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in pts {
        let (dx, dy) = (p[0] - cx, p[1] - cy);
        sxx += dx * dx / n;
        syy += dy * dy / n;
        sxy += dx * dy / n;
    }
    let tr = sxx + syy;
    let det = sxx * syy - sxy * sxy;
    let disc = (tr * tr / 4.0 - det).max(0.0).sqrt();
    let (l1, l2) = (tr / 2.0 + disc, (tr / 2.0 - disc).max(0.0));
    if l1 <= 0.0 {
        return (0.0, 0.0);
    }
    ((l2 / l1).sqrt(), l1.sqrt())
}

/// Refuses point sets that cannot determine a homography: fewer than 4 pairs, or world or
/// pixel points (nearly) on one line, or three of four on a line.
pub fn check_geometry(world: &[[f64; 2]], pixel: &[[f64; 2]]) -> Result<(), TrackError> {
    if world.len() < 4 || world.len() != pixel.len() {
        return Err(TrackError::calibration(
            format!("{} point pairs", world.len().min(pixel.len())),
            "a plane homography needs at least 4 pixel/world pairs, not three on one line",
        ));
    }
    for (pts, what) in [(world, "world"), (pixel, "pixel")] {
        let (ratio, _) = spread(pts);
        if ratio < 1e-3 {
            return Err(TrackError::calibration(
                format!(
                    "the {} {what} points lie on one line (spread ratio {ratio:.1e})",
                    pts.len()
                ),
                "add points off that line: use the corners of the grid sheet, not one row",
            ));
        }
    }
    if world.len() == 4 {
        for skip in 0..4 {
            let three: Vec<[f64; 2]> = (0..4).filter(|&k| k != skip).map(|k| world[k]).collect();
            if spread(&three).0 < 1e-3 {
                return Err(TrackError::calibration(
                    "three of the 4 world points lie on one line",
                    "with 4 points, use 4 corners of a quadrilateral (or give more points)",
                ));
            }
        }
    }
    Ok(())
}

/// The DLT homography `world (m) -> pixel`, scaled to `h33 = 1` when possible.
pub fn dlt(world: &[[f64; 2]], pixel: &[[f64; 2]]) -> Result<Matrix3<f64>, TrackError> {
    check_geometry(world, pixel)?;
    let tw = normalizing_transform(world);
    let tp = normalizing_transform(pixel);
    let n = world.len();
    let mut a = DMatrix::<f64>::zeros(2 * n.max(5), 9);
    for k in 0..n {
        let w = super::camera::apply(&tw, world[k]).expect("affine");
        let p = super::camera::apply(&tp, pixel[k]).expect("affine");
        let (x, y, u, v) = (w[0], w[1], p[0], p[1]);
        let r = 2 * k;
        a.row_mut(r)
            .copy_from_slice(&[-x, -y, -1.0, 0.0, 0.0, 0.0, u * x, u * y, u]);
        a.row_mut(r + 1)
            .copy_from_slice(&[0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y, v]);
    }
    // Zero rows pad 4 points to a square-enough system so the SVD returns all 9 vectors.
    let svd = a.svd(false, true);
    let vt = svd.v_t.expect("V^T requested");
    let (imin, _) =
        svd.singular_values
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |(bi, bv), (i, &s)| {
                    if s < bv {
                        (i, s)
                    } else {
                        (bi, bv)
                    }
                },
            );
    let h = vt.row(imin);
    let hn = Matrix3::new(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8]);
    let tp_inv = tp.try_inverse().expect("similarity");
    let mut hm = tp_inv * hn * tw;
    let s = if hm[(2, 2)].abs() > 1e-12 {
        hm[(2, 2)]
    } else {
        hm.norm()
    };
    hm /= s;
    if !hm.iter().all(|v| v.is_finite()) || hm.determinant().abs() < 1e-300 {
        return Err(TrackError::calibration(
            "the points do not determine an invertible homography",
            "check that each pixel is paired with its own world point",
        ));
    }
    Ok(hm)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calib::camera::apply;

    #[test]
    fn recovers_a_perspective_homography_from_four_points() {
        let h = Matrix3::new(400.0, 20.0, 100.0, -10.0, -410.0, 420.0, 0.05, -0.08, 1.0);
        let world = [[0.0, 0.0], [1.2, 0.0], [1.2, 0.9], [0.0, 0.9], [0.5, 0.4]];
        let pixel: Vec<[f64; 2]> = world.iter().map(|w| apply(&h, *w).unwrap()).collect();
        let got = dlt(&world[..4], &pixel[..4]).unwrap();
        let q = apply(&got, world[4]).unwrap();
        let p = apply(&h, world[4]).unwrap();
        assert!((q[0] - p[0]).abs() < 1e-8 && (q[1] - p[1]).abs() < 1e-8);
    }

    #[test]
    fn collinear_points_are_refused() {
        let world = [[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [0.3, 0.0], [0.4, 0.0]];
        let pixel = [
            [0.0, 0.0],
            [10.0, 1.0],
            [20.0, 2.0],
            [30.0, 4.0],
            [40.0, 3.0],
        ];
        let e = dlt(&world, &pixel).unwrap_err().to_string();
        assert!(e.contains("world points lie on one line"), "{e}");
        let e = dlt(&world[..3], &pixel[..3]).unwrap_err().to_string();
        assert!(e.contains("at least 4"), "{e}");
    }
}
