//! Minkowski dilation of the obstacles by a disk of radius w/2 (ch 7.1.1, fig 7.1).
//!
//! A convex part P grown by a disk D_r is exactly the round convex shape "P with border
//! radius r" (parry2d `RoundShape<ConvexPolygon>`); a non-convex obstacle is split into
//! convex parts first (exact decomposition), and its dilation is the union of the parts'
//! dilations. The penalty of eq 7.3-7.4 needs straight edges, so each rounded part also
//! gets an outer polygon: the offset edges are exact, and every corner arc of angle alpha
//! is replaced by `m` tangent segments whose corners lie at radius r / cos(alpha / 2m).
//! The polygon contains the exact shape and is at most `edge_error_m` away from it
//! (r (1 / cos(alpha / 2m) - 1) <= edge_error_m), so avoiding its edges implies avoiding
//! the exact shape that the final verification uses.

use parry2d_f64::math::Pose as Iso;
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::{ConvexPolygon, RoundShape, SharedShape};

use crate::error::PlanError;
use crate::geometry::{convex_decomposition, cross, Aabb, Vec2};
use crate::map::Obstacle;

/// One convex part of an obstacle, grown.
#[derive(Debug, Clone)]
pub struct ExpandedPart {
    /// The exact grown part (round convex polygon).
    pub shape: SharedShape,
    /// The original (not grown) convex part, for clearance.
    pub original: ConvexPolygon,
    /// Outer polygonal approximation of the grown part (CCW).
    pub approx: Vec<Vec2>,
    /// Bounding box of `approx` (which contains `shape`).
    pub aabb: Aabb,
}

/// An obstacle grown by half the vehicle width.
#[derive(Debug, Clone)]
pub struct ExpandedObstacle {
    /// Index in the map.
    pub index: usize,
    /// `#index 'name'` for messages.
    pub label: String,
    /// Grown convex parts.
    pub parts: Vec<ExpandedPart>,
    /// All edges of the parts' outer polygons (the edges j of eq 7.3).
    pub edges: Vec<(Vec2, Vec2)>,
    /// Bounding box of all parts.
    pub aabb: Aabb,
    /// Bounding box of the original outline.
    pub original_aabb: Aabb,
}

/// The outer polygon of a CCW convex polygon grown by `r`, at most `max_error` outside the
/// exact rounded shape.
pub fn dilate_convex(vertices: &[Vec2], r: f64, max_error: f64) -> Vec<Vec2> {
    let n = vertices.len();
    let normal = |a: Vec2, b: Vec2| {
        let e = (b - a).normalize();
        Vec2::new(e.y, -e.x)
    };
    // Largest half-angle of one tangent segment that keeps the error within bounds.
    let half = (1.0 / (1.0 + max_error / r)).acos().max(1e-6);
    let mut out = Vec::with_capacity(n * 6);
    for i in 0..n {
        let prev = vertices[(i + n - 1) % n];
        let v = vertices[i];
        let next = vertices[(i + 1) % n];
        let n1 = normal(prev, v);
        let n2 = normal(v, next);
        let alpha = cross(n1, n2).atan2(n1.dot(n2));
        out.push(v + n1 * r);
        if alpha > 1e-12 {
            let m = (alpha / (2.0 * half)).ceil().max(1.0) as usize;
            let step = alpha / m as f64;
            let radius = r / (0.5 * step).cos();
            let phi1 = n1.y.atan2(n1.x);
            for j in 0..m {
                let phi = phi1 + (j as f64 + 0.5) * step;
                out.push(v + Vec2::new(phi.cos(), phi.sin()) * radius);
            }
            out.push(v + n2 * r);
        }
    }
    out.dedup_by(|a, b| (*a - *b).length() < 1e-15);
    if out.len() > 1 && (out[0] - out[out.len() - 1]).length() < 1e-15 {
        out.pop();
    }
    out
}

impl ExpandedObstacle {
    /// Grows `obstacle` by `r` (m), with polygonal edges at most `max_error` (m) outside.
    pub fn new(obstacle: &Obstacle, r: f64, max_error: f64) -> Result<Self, PlanError> {
        let label = obstacle.label();
        let pieces = convex_decomposition(&obstacle.vertices);
        if pieces.is_empty() {
            return Err(PlanError::Obstacle {
                index: obstacle.index,
                label,
                problem: "could not be split into convex parts".into(),
                fix: "check that the outline is a simple polygon listed in order".into(),
            });
        }
        let mut parts = Vec::with_capacity(pieces.len());
        let mut edges = Vec::new();
        for piece in pieces {
            let original = ConvexPolygon::from_convex_polyline(piece.clone());
            let Some(original) = original else { continue };
            let shape = SharedShape::new(RoundShape {
                inner_shape: original.clone(),
                border_radius: r,
            });
            let approx = dilate_convex(original.points(), r, max_error);
            let m = approx.len();
            for k in 0..m {
                edges.push((approx[k], approx[(k + 1) % m]));
            }
            parts.push(ExpandedPart {
                shape,
                aabb: Aabb::of(&approx),
                original,
                approx,
            });
        }
        if parts.is_empty() {
            return Err(PlanError::Obstacle {
                index: obstacle.index,
                label,
                problem: "is too thin to keep any convex part".into(),
                fix: "give the obstacle a non-zero thickness".into(),
            });
        }
        let mut aabb = parts[0].aabb;
        for p in &parts[1..] {
            aabb.min = aabb.min.min(p.aabb.min);
            aabb.max = aabb.max.max(p.aabb.max);
        }
        Ok(Self {
            index: obstacle.index,
            label,
            parts,
            edges,
            aabb,
            original_aabb: Aabb::of(&obstacle.vertices),
        })
    }

    /// Whether `p` lies inside the exact grown obstacle.
    pub fn contains(&self, p: Vec2) -> bool {
        self.aabb.overlaps(&Aabb { min: p, max: p })
            && self
                .parts
                .iter()
                .any(|part| part.shape.contains_point(&Iso::IDENTITY, p))
    }

    /// Whether `p` lies inside the original obstacle.
    pub fn original_contains(&self, p: Vec2) -> bool {
        self.parts
            .iter()
            .any(|part| part.original.contains_point(&Iso::IDENTITY, p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry2d_f64::query::PointQuery;

    fn square() -> Vec<Vec2> {
        vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ]
    }

    #[test]
    fn outer_polygon_contains_exact_shape_within_error() {
        let r = 0.007;
        let eps = 5e-5;
        let approx = dilate_convex(&square(), r, eps);
        let exact = RoundShape {
            inner_shape: ConvexPolygon::from_convex_polyline(square()).unwrap(),
            border_radius: r,
        };
        // Every approximation vertex is outside (or on) the exact shape and within eps.
        for p in &approx {
            let d = exact.distance_to_point(&Iso::IDENTITY, *p, true);
            assert!(d >= -1e-12 && d <= eps + 1e-12, "vertex {p:?} at {d}");
        }
        // Dense points on the exact boundary lie inside the approximation polygon.
        let poly = ConvexPolygon::from_convex_polyline(approx.clone()).unwrap();
        for k in 0..400 {
            let a = k as f64 / 400.0 * std::f64::consts::TAU;
            let p = Vec2::new(0.5, 0.5) + Vec2::new(a.cos(), a.sin()) * 2.0;
            let proj = exact.project_point(&Iso::IDENTITY, p, true).point;
            assert!(poly.distance_to_point(&Iso::IDENTITY, proj, true) < 1e-12);
        }
        // A 90-degree corner with r = 7 mm, eps = 50 um: one segment may span at most
        // 2 acos(1 / (1 + eps / r)) = 0.238 rad, so 7 tangent segments per corner.
        assert_eq!(approx.len(), 4 * (2 + 7));
    }

    #[test]
    fn concave_obstacle_is_union_of_rounded_parts() {
        let l = Obstacle {
            index: 3,
            name: Some("ell".into()),
            vertices: [
                (0.0, 0.0),
                (0.2, 0.0),
                (0.2, 0.1),
                (0.1, 0.1),
                (0.1, 0.2),
                (0.0, 0.2),
            ]
            .iter()
            .map(|&(x, y)| Vec2::new(x, y))
            .collect(),
        };
        let e = ExpandedObstacle::new(&l, 0.01, 1e-5).unwrap();
        assert!(e.parts.len() >= 2);
        // Inside the notch, 5 mm from both inner walls: covered by the dilation.
        assert!(e.contains(Vec2::new(0.105, 0.105)));
        // Deep in the notch corner region but farther than r from the L: free.
        assert!(!e.contains(Vec2::new(0.115, 0.115)));
        // Near the outer corner, on the diagonal at distance 0.0099 < r: covered.
        let d = 0.0099 / 2f64.sqrt();
        assert!(e.contains(Vec2::new(0.2 + d, -d)));
        assert!(!e.contains(Vec2::new(0.2 + 0.0075, -0.0075)));
        assert_eq!(e.label, "#3 'ell'");
    }
}
