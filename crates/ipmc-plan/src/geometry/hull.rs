//! Convex hull of a point set (Andrew's monotone chain), counter-clockwise with collinear
//! points removed. Used to bound the area a vehicle line sweeps between two path samples.

use super::{cross, Vec2};

/// The counter-clockwise convex hull of `points`. Returns fewer than three points when
/// the input is degenerate (one point, or all points on one line: then the two extremes).
pub fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut pts: Vec<Vec2> = points.to_vec();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup_by(|a, b| (*a - *b).length_squared() == 0.0);
    if pts.len() < 3 {
        return pts;
    }
    let scale = pts
        .iter()
        .map(|p| (*p - pts[0]).length_squared())
        .fold(0.0, f64::max);
    let eps = 1e-14 * scale;
    let mut hull: Vec<Vec2> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(
                    hull[hull.len() - 1] - hull[hull.len() - 2],
                    p - hull[hull.len() - 2],
                ) <= eps
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    if hull.len() < 3 {
        // All points collinear: return the two extremes.
        return vec![pts[0], pts[pts.len() - 1]];
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_interior_and_edge_points() {
        let pts = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.5, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(0.5, 0.5),
        ];
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        let area: f64 = (0..h.len())
            .map(|i| cross(h[i], h[(i + 1) % h.len()]))
            .sum::<f64>()
            / 2.0;
        assert!((area - 1.0).abs() < 1e-15);
    }

    #[test]
    fn collinear_gives_extremes() {
        let h = convex_hull(&[
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(1.0, 1.0),
        ]);
        assert_eq!(h, vec![Vec2::new(0.0, 0.0), Vec2::new(2.0, 2.0)]);
    }
}
