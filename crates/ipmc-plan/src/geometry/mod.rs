//! Plane geometry shared by the planner: vectors and angles, the parametric segment
//! intersection of eq 7.3-7.4, convex hulls, simple-polygon checks and the exact convex
//! decomposition of non-convex obstacles.

mod angle;
mod decompose;
mod hull;
mod polygon;
mod segment;

pub use angle::{unit, unwrap_angles, wrap_angle, wrap_two_pi};
pub use decompose::{convex_decomposition, triangulate};
pub use hull::convex_hull;
pub use polygon::{polygon_defect, signed_area, Aabb, PolygonDefect};
pub use segment::{segment_parameters, segments_intersect};

/// The planar vector type used throughout (parry2d-f64's `DVec2`, in metres).
pub type Vec2 = parry2d_f64::math::Vector;

/// 2D cross product (z component of `a x b`).
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}
