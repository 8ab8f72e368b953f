//! Parametric intersection of two segments, the quantity behind the collision-severity
//! penalty of eq 7.3-7.4: the vehicle line is `A + u (B - A)` and an obstacle edge is
//! `C + v (D - C)`; the two cross when both `u` and `v` lie in [0, 1].

use super::{cross, Vec2};

/// The parameters `(u, v)` where the lines through `a-b` and `c-d` meet, or `None` when
/// they are parallel (including collinear).
pub fn segment_parameters(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> Option<(f64, f64)> {
    let r = b - a;
    let s = d - c;
    let denom = cross(r, s);
    let scale = r.length() * s.length();
    if denom.abs() <= 1e-14 * scale.max(f64::MIN_POSITIVE) {
        return None;
    }
    let q = c - a;
    let u = cross(q, s) / denom;
    let v = cross(q, r) / denom;
    Some((u, v))
}

/// Whether the closed segments `a-b` and `c-d` share a point (collinear overlaps included).
pub fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let o1 = orient(a, b, c);
    let o2 = orient(a, b, d);
    let o3 = orient(c, d, a);
    let o4 = orient(c, d, b);
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    (o1 == 0.0 && on_segment(a, b, c))
        || (o2 == 0.0 && on_segment(a, b, d))
        || (o3 == 0.0 && on_segment(c, d, a))
        || (o4 == 0.0 && on_segment(c, d, b))
}

fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    let v = cross(b - a, c - a);
    // Exact zero only matters for touching configurations; a relative threshold keeps
    // rounding noise from turning a clean crossing into a "touch".
    let scale = (b - a).length() * (c - a).length();
    if v.abs() <= 1e-12 * scale {
        0.0
    } else {
        v.signum()
    }
}

fn on_segment(a: Vec2, b: Vec2, p: Vec2) -> bool {
    p.x >= a.x.min(b.x) - 1e-15
        && p.x <= a.x.max(b.x) + 1e-15
        && p.y >= a.y.min(b.y) - 1e-15
        && p.y <= a.y.max(b.y) + 1e-15
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_midpoints() {
        let (u, v) = segment_parameters(
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(1.5, -1.0),
            Vec2::new(1.5, 3.0),
        )
        .unwrap();
        assert!((u - 0.75).abs() < 1e-15);
        assert!((v - 0.25).abs() < 1e-15);
    }

    #[test]
    fn parallel_has_no_parameters() {
        assert!(segment_parameters(
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0)
        )
        .is_none());
    }

    #[test]
    fn touching_and_collinear_overlap_intersect() {
        let a = Vec2::new(0.0, 0.0);
        let b = Vec2::new(1.0, 0.0);
        assert!(segments_intersect(
            a,
            b,
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0)
        ));
        assert!(segments_intersect(
            a,
            b,
            Vec2::new(0.5, 0.0),
            Vec2::new(2.0, 0.0)
        ));
        assert!(!segments_intersect(
            a,
            b,
            Vec2::new(1.1, 0.0),
            Vec2::new(2.0, 0.0)
        ));
    }
}
