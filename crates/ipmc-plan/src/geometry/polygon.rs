//! Simple-polygon checks for obstacle outlines: finiteness, vertex count, duplicate
//! vertices, zero area and self-intersection, plus the signed area (orientation) and an
//! axis-aligned bounding box used to skip far-away obstacles quickly.

use super::{cross, segments_intersect, Vec2};

/// An axis-aligned bounding box in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Aabb {
    /// The box around `points` (which must not be empty).
    pub fn of(points: &[Vec2]) -> Self {
        let mut min = Vec2::new(f64::INFINITY, f64::INFINITY);
        let mut max = Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for p in points {
            min = min.min(*p);
            max = max.max(*p);
        }
        Self { min, max }
    }

    /// The box grown by `r` on every side.
    pub fn grown(self, r: f64) -> Self {
        Self {
            min: self.min - Vec2::splat(r),
            max: self.max + Vec2::splat(r),
        }
    }

    /// Whether two boxes overlap (touching counts).
    pub fn overlaps(&self, other: &Aabb) -> bool {
        self.min.x <= other.max.x
            && other.min.x <= self.max.x
            && self.min.y <= other.max.y
            && other.min.y <= self.max.y
    }

    /// A lower bound of the distance between anything inside the two boxes.
    pub fn distance(&self, other: &Aabb) -> f64 {
        let dx = (other.min.x - self.max.x)
            .max(self.min.x - other.max.x)
            .max(0.0);
        let dy = (other.min.y - self.max.y)
            .max(self.min.y - other.max.y)
            .max(0.0);
        (dx * dx + dy * dy).sqrt()
    }
}

/// Twice-free signed area: positive for counter-clockwise vertex order.
pub fn signed_area(vertices: &[Vec2]) -> f64 {
    let n = vertices.len();
    (0..n)
        .map(|i| cross(vertices[i], vertices[(i + 1) % n]))
        .sum::<f64>()
        / 2.0
}

/// What is wrong with a polygon outline.
#[derive(Debug, Clone, PartialEq)]
pub enum PolygonDefect {
    /// Fewer than three vertices.
    TooFewVertices(usize),
    /// A coordinate is NaN or infinite (vertex index).
    NonFinite(usize),
    /// Two vertices coincide (indices).
    DuplicateVertex(usize, usize),
    /// All vertices lie on one line.
    ZeroArea,
    /// Two non-adjacent edges cross or touch (edge `i` runs from vertex `i` to `i + 1`).
    SelfIntersecting(usize, usize),
}

/// Checks that `vertices` describe a simple polygon; `None` means it is fine.
pub fn polygon_defect(vertices: &[Vec2]) -> Option<PolygonDefect> {
    let n = vertices.len();
    if n < 3 {
        return Some(PolygonDefect::TooFewVertices(n));
    }
    if let Some(i) = vertices
        .iter()
        .position(|p| !p.x.is_finite() || !p.y.is_finite())
    {
        return Some(PolygonDefect::NonFinite(i));
    }
    let extent = {
        let b = Aabb::of(vertices);
        (b.max - b.min).length()
    };
    for i in 0..n {
        for j in i + 1..n {
            if (vertices[i] - vertices[j]).length() <= 1e-12 * extent.max(1e-300) {
                return Some(PolygonDefect::DuplicateVertex(i, j));
            }
        }
    }
    for i in 0..n {
        let (a, b) = (vertices[i], vertices[(i + 1) % n]);
        for j in i + 1..n {
            // Adjacent edges share a vertex by construction; skip them.
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            let (c, d) = (vertices[j], vertices[(j + 1) % n]);
            if segments_intersect(a, b, c, d) {
                return Some(PolygonDefect::SelfIntersecting(i, j));
            }
        }
    }
    if signed_area(vertices).abs() <= 1e-12 * extent * extent {
        return Some(PolygonDefect::ZeroArea);
    }
    // Adjacent edges folding back onto each other (a spike) also make the outline
    // non-simple: the two edges overlap along a line.
    for i in 0..n {
        let prev = vertices[(i + n - 1) % n];
        let cur = vertices[i];
        let next = vertices[(i + 1) % n];
        let e1 = cur - prev;
        let e2 = next - cur;
        if cross(e1, e2).abs() <= 1e-12 * e1.length() * e2.length() && e1.dot(e2) < 0.0 {
            return Some(PolygonDefect::SelfIntersecting((i + n - 1) % n, i));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(p: &[(f64, f64)]) -> Vec<Vec2> {
        p.iter().map(|&(x, y)| Vec2::new(x, y)).collect()
    }

    #[test]
    fn square_is_fine_and_ccw() {
        let sq = v(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        assert_eq!(polygon_defect(&sq), None);
        assert!((signed_area(&sq) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bow_tie_is_self_intersecting() {
        let bow = v(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]);
        assert!(matches!(
            polygon_defect(&bow),
            Some(PolygonDefect::SelfIntersecting(_, _))
        ));
    }

    #[test]
    fn degenerate_inputs_are_named() {
        assert_eq!(
            polygon_defect(&v(&[(0.0, 0.0), (1.0, 0.0)])),
            Some(PolygonDefect::TooFewVertices(2))
        );
        assert_eq!(
            polygon_defect(&v(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)])),
            Some(PolygonDefect::ZeroArea)
        );
        assert_eq!(
            polygon_defect(&v(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (1.0, 0.0)])),
            Some(PolygonDefect::DuplicateVertex(1, 3))
        );
        assert_eq!(
            polygon_defect(&v(&[(0.0, 0.0), (f64::NAN, 0.0), (1.0, 1.0)])),
            Some(PolygonDefect::NonFinite(1))
        );
    }

    #[test]
    fn aabb_distance_is_a_lower_bound() {
        let a = Aabb::of(&v(&[(0.0, 0.0), (1.0, 1.0)]));
        let b = Aabb::of(&v(&[(4.0, 5.0), (6.0, 6.0)]));
        assert!((a.distance(&b) - 5.0).abs() < 1e-15);
        assert!(!a.overlaps(&b));
    }
}
