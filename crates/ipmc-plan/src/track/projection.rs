//! The vehicle relative to its planned path: the nearest point on the path polyline (arc
//! length `s*`), the signed cross-track distance `e` (positive when the vehicle is to the
//! left of the path, looking along it), the path tangent `gamma(s*)` there, and the
//! line-of-sight heading `psi = gamma(s*) - atan(e / Delta)`.
//!
//! The line-of-sight law aims the vehicle at the path point `Delta` ahead of its nearest
//! point. For a vehicle that holds that heading exactly, `de/ds = -e / sqrt(e^2 + Delta^2)`:
//! the offset shrinks monotonically, without crossing the path, over a few `Delta` of
//! travel. The seed's scheme (ch 7.3) has no such term: its heading reference is a function
//! of time only, so a lateral offset, once made, stays.

use crate::geometry::{cross, unwrap_angles, Vec2};
use crate::path::Path;

/// Where a point lies relative to the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Arc length of the nearest path point, m.
    pub s_m: f64,
    /// The nearest path point, m.
    pub point: Vec2,
    /// Path tangent (planned heading, unwrapped like the ch 7.2 references) there, rad.
    pub tangent_heading_rad: f64,
    /// Signed cross-track distance, m: positive to the left of the path, negative to the
    /// right. Past the end of the path it is the offset from the last segment's line.
    pub cross_track_m: f64,
    /// Distance to the nearest path point, m (equals `|cross_track_m|` alongside the path).
    pub distance_m: f64,
}

/// A planned path as a polyline with arc lengths and unwrapped tangent headings.
#[derive(Debug, Clone)]
pub struct PathTrack {
    points: Vec<Vec2>,
    s_m: Vec<f64>,
    headings_rad: Vec<f64>,
}

impl PathTrack {
    /// The polyline of a planned path's centre-of-mass samples.
    pub fn from_path(path: &Path) -> Self {
        let points = path.samples.iter().map(|s| s.pose.com()).collect();
        let s_m = path.samples.iter().map(|s| s.s_m).collect();
        let headings: Vec<f64> = path.samples.iter().map(|s| s.pose.heading_rad).collect();
        Self {
            points,
            s_m,
            headings_rad: unwrap_angles(&headings),
        }
    }

    /// A polyline from `(x_m, y_m, heading_rad)` points; the arc length is the sum of the
    /// chord lengths.
    pub fn from_points(points: &[(f64, f64, f64)]) -> Self {
        let pts: Vec<Vec2> = points.iter().map(|p| Vec2::new(p.0, p.1)).collect();
        let mut s = Vec::with_capacity(pts.len());
        let mut acc = 0.0;
        for (k, p) in pts.iter().enumerate() {
            if k > 0 {
                acc += (*p - pts[k - 1]).length();
            }
            s.push(acc);
        }
        let headings: Vec<f64> = points.iter().map(|p| p.2).collect();
        Self {
            points: pts,
            s_m: s,
            headings_rad: unwrap_angles(&headings),
        }
    }

    /// Total arc length, m.
    pub fn length_m(&self) -> f64 {
        self.s_m.last().copied().unwrap_or(0.0)
    }

    /// The nearest point among the segments that overlap the arc-length window
    /// `[s_lo_m, s_hi_m]` (the whole path for an infinite window). `None` only for a path
    /// with fewer than two points.
    pub fn nearest(&self, p: Vec2, s_lo_m: f64, s_hi_m: f64) -> Option<Projection> {
        let mut best: Option<(f64, Projection)> = None;
        for k in 0..self.points.len().saturating_sub(1) {
            let (s0, s1) = (self.s_m[k], self.s_m[k + 1]);
            if s1 < s_lo_m || s0 > s_hi_m {
                continue;
            }
            let (a, b) = (self.points[k], self.points[k + 1]);
            let d = b - a;
            let len2 = d.length_squared();
            if len2 <= 0.0 {
                continue;
            }
            let f = ((p - a).dot(d) / len2).clamp(0.0, 1.0);
            let q = a + d * f;
            let dist2 = (p - q).length_squared();
            if best.as_ref().is_some_and(|(b2, _)| *b2 <= dist2) {
                continue;
            }
            let dir = d / len2.sqrt();
            let h = self.headings_rad[k] + f * (self.headings_rad[k + 1] - self.headings_rad[k]);
            best = Some((
                dist2,
                Projection {
                    s_m: s0 + f * (s1 - s0),
                    point: q,
                    tangent_heading_rad: h,
                    cross_track_m: cross(dir, p - q),
                    distance_m: dist2.sqrt(),
                },
            ));
        }
        best.map(|(_, pr)| pr)
    }

    /// The nearest point of the whole path.
    pub fn nearest_global(&self, p: Vec2) -> Option<Projection> {
        self.nearest(p, f64::NEG_INFINITY, f64::INFINITY)
    }
}

/// Follows a vehicle along a [`PathTrack`]: each update searches only near the previous
/// nearest point (a quarter window behind, a window ahead), so a path that passes close to
/// itself cannot capture the vehicle on the wrong leg.
#[derive(Debug, Clone)]
pub struct PathTracker {
    track: PathTrack,
    s_m: f64,
    window_m: f64,
}

impl PathTracker {
    /// Starts at the beginning of `track`, searching `window_m` ahead.
    pub fn new(track: PathTrack, window_m: f64) -> Self {
        Self {
            track,
            s_m: 0.0,
            window_m,
        }
    }

    /// The path being followed.
    pub fn track(&self) -> &PathTrack {
        &self.track
    }

    /// The arc length of the last nearest point, m.
    pub fn s_m(&self) -> f64 {
        self.s_m
    }

    /// Projects the vehicle position `p` and moves the tracker there.
    pub fn update(&mut self, p: Vec2) -> Option<Projection> {
        let pr =
            self.track
                .nearest(p, self.s_m - 0.25 * self.window_m, self.s_m + self.window_m)?;
        self.s_m = pr.s_m;
        Some(pr)
    }
}

/// The line-of-sight heading (rad) toward the path point `lookahead_m` ahead of the nearest
/// one: `gamma(s*) - atan(e / Delta)`.
pub fn los_heading(projection: &Projection, lookahead_m: f64) -> f64 {
    projection.tangent_heading_rad - (projection.cross_track_m / lookahead_m).atan()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn straight() -> PathTrack {
        PathTrack::from_points(&[(0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (1.0, 0.0, 0.0)])
    }

    #[test]
    fn straight_path_cross_track_sign_and_los_angle() {
        let t = straight();
        let p = t.nearest_global(Vec2::new(0.3, 0.02)).unwrap();
        assert!((p.s_m - 0.3).abs() < 1e-15 && (p.cross_track_m - 0.02).abs() < 1e-15);
        // 2 cm to the left with a 5 cm look-ahead: steer right by atan(0.4) = 21.80 deg.
        let h = los_heading(&p, 0.05);
        assert!(
            (h.to_degrees() + 21.801_409).abs() < 1e-5,
            "{}",
            h.to_degrees()
        );
        let r = t.nearest_global(Vec2::new(0.7, -0.01)).unwrap();
        assert!((r.cross_track_m + 0.01).abs() < 1e-15);
        assert!(los_heading(&r, 0.05) > 0.0);
        // Past the end: the offset from the last segment's line, and the distance to the end.
        let e = t.nearest_global(Vec2::new(1.03, 0.04)).unwrap();
        assert!((e.cross_track_m - 0.04).abs() < 1e-15 && (e.distance_m - 0.05).abs() < 1e-12);
    }

    #[test]
    fn circle_cross_track_matches_the_radius_difference() {
        // A counter-clockwise circle of radius 0.2 m in 1 degree steps: outside is the right.
        let pts: Vec<(f64, f64, f64)> = (0..=180)
            .map(|k| {
                let a = f64::from(k).to_radians();
                (0.2 * a.cos(), 0.2 * a.sin(), a + PI / 2.0)
            })
            .collect();
        let t = PathTrack::from_points(&pts);
        let a = 40f64.to_radians();
        let p = t
            .nearest_global(Vec2::new(0.25 * a.cos(), 0.25 * a.sin()))
            .unwrap();
        // The chord sits inside the circle by at most r (1 - cos 0.5 deg) = 7.6e-6 m.
        assert!((p.cross_track_m + 0.05).abs() < 1e-5, "{}", p.cross_track_m);
        assert!((p.s_m - 0.2 * a).abs() < 1e-4, "{}", p.s_m);
        assert!((p.tangent_heading_rad - (a + PI / 2.0)).abs() < 1e-9);
    }

    #[test]
    fn tracker_stays_on_its_leg_of_a_hairpin() {
        // Out along y = 0, round a hairpin, back along y = 0.03.
        let mut pts = vec![(0.0, 0.0, 0.0), (0.5, 0.0, 0.0)];
        for k in 1..=10 {
            let a = -PI / 2.0 + PI * f64::from(k) / 10.0;
            pts.push((0.5 + 0.015 * a.cos(), 0.015 + 0.015 * a.sin(), a + PI / 2.0));
        }
        pts.push((0.0, 0.03, PI));
        let mut tr = PathTracker::new(PathTrack::from_points(&pts), 0.10);
        // A vehicle on the first leg drifting up to 2.5 cm: nearer the return leg, but the
        // tracker keeps it on the outbound one.
        for k in 0..=40 {
            let x = 0.05 + 0.005 * f64::from(k);
            let p = tr.update(Vec2::new(x, 0.025)).unwrap();
            assert!((p.s_m - x).abs() < 1e-12, "x {x}: s {}", p.s_m);
            assert!((p.cross_track_m - 0.025).abs() < 1e-12);
        }
        let g = tr.track().nearest_global(Vec2::new(0.1, 0.025)).unwrap();
        assert!(g.s_m > 0.5, "the global search snaps to the return leg");
    }

    #[test]
    fn line_of_sight_brings_a_unicycle_onto_the_path_without_crossing() {
        let t = straight();
        let mut tr = PathTracker::new(t, 0.10);
        let (mut x, mut y) = (0.0, -0.03);
        let ds = 1e-4;
        let mut last = f64::INFINITY;
        while x < 0.6 {
            let p = tr.update(Vec2::new(x, y)).unwrap();
            let e = p.cross_track_m;
            assert!(
                e <= 0.0 && e.abs() <= last + 1e-12,
                "offset grew or crossed: {e}"
            );
            last = e.abs();
            let h = los_heading(&p, 0.05);
            x += ds * h.cos();
            y += ds * h.sin();
        }
        // de/ds = -e / sqrt(e^2 + Delta^2): after 0.6 m (12 look-aheads) the 3 cm offset
        // has shrunk below exp(-10) of itself.
        assert!(y.abs() < 0.03 * (-10f64).exp(), "{y}");
    }
}
