//! Clearance of the path a vehicle actually swam (fig 7.6) from the ORIGINAL obstacles and
//! the tank walls, with exact parry2d distance queries: for each recorded pose, the R x w
//! body rectangle and its centre line (tail to centre of mass, the line the planner
//! reasons about) against every convex part of every obstacle as the map gives it, not
//! grown. A body distance of zero (touching or overlapping) is a collision; it is a result to
//! report, not an error.

use parry2d_f64::math::Pose as Iso;
use parry2d_f64::query;
use parry2d_f64::shape::{Cuboid, Segment};

use crate::geometry::{Aabb, Vec2};
use crate::map::Pose;
use crate::world::World;

/// What the vehicle body touched.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BodyContact {
    /// The tank wall (the workspace boundary).
    Wall,
    /// An original obstacle: index in the map and its label (`#2 'third'`).
    Obstacle {
        /// Zero-based index in the map's `obstacles`.
        index: usize,
        /// `#index` or `#index 'name'`.
        label: String,
    },
}

impl BodyContact {
    /// `the wall` or `obstacle #2 'third'`.
    pub fn describe(&self) -> String {
        match self {
            BodyContact::Wall => "the tank wall".to_string(),
            BodyContact::Obstacle { label, .. } => format!("obstacle {label}"),
        }
    }
}

/// The clearance measures of an actual path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathClearance {
    /// Smallest distance from the body rectangle to an original obstacle, m (infinite
    /// without obstacles, 0 when they overlap).
    pub min_body_m: f64,
    /// When it occurred, s.
    pub min_body_t_s: f64,
    /// The obstacle it was measured to.
    pub nearest: Option<BodyContact>,
    /// Smallest distance from the centre line (tail to centre of mass) to an original
    /// obstacle, m; the body touches when this falls below half the width.
    pub min_line_m: f64,
    /// Smallest distance from the body's corners to the walls, m (negative outside).
    pub min_wall_m: f64,
    /// The first collision: time (s) and what was hit.
    pub first_collision: Option<(f64, BodyContact)>,
    /// How many of the poses were in collision.
    pub colliding_poses: usize,
    /// How many poses were checked.
    pub poses: usize,
}

impl PathClearance {
    /// Whether the body overlapped an obstacle or left the workspace at any pose.
    pub fn collided(&self) -> bool {
        self.first_collision.is_some()
    }
}

/// Checks every `(t_s, pose)` of an actual path against the world's original obstacles and
/// walls.
pub fn actual_path_clearance(world: &World, poses: &[(f64, Pose)]) -> PathClearance {
    let v = world.problem.vehicle;
    let rect = Cuboid::new(Vec2::new(0.5 * v.length_m, 0.5 * v.width_m));
    let mut out = PathClearance {
        min_body_m: f64::INFINITY,
        min_body_t_s: f64::NAN,
        nearest: None,
        min_line_m: f64::INFINITY,
        min_wall_m: f64::INFINITY,
        first_collision: None,
        colliding_poses: 0,
        poses: poses.len(),
    };
    for (t, pose) in poses {
        let (tail, com) = (pose.tail(v.length_m), pose.com());
        let mid = (tail + com) * 0.5;
        let iso = Iso::new(mid, pose.heading_rad);
        let line = Segment::new(tail, com);
        let body_aabb = Aabb::of(&[tail, com]).grown(v.half_width_m());
        let mut hit: Option<BodyContact> = None;
        for (o, orig) in world.obstacles.iter().zip(&world.problem.obstacles) {
            // Parts farther than the best so far cannot lower either minimum.
            let reach = out.min_line_m.max(out.min_body_m);
            if o.original_aabb.distance(&body_aabb) > reach && hit.is_some() {
                continue;
            }
            for part in &o.parts {
                let body = query::distance(&iso, &rect, &Iso::IDENTITY, &part.original)
                    .map_or(0.0, |d| d.distance);
                let line_d = query::distance(&Iso::IDENTITY, &line, &Iso::IDENTITY, &part.original)
                    .map_or(0.0, |d| d.distance);
                out.min_line_m = out.min_line_m.min(line_d);
                if body < out.min_body_m {
                    out.min_body_m = body;
                    out.min_body_t_s = *t;
                    out.nearest = Some(BodyContact::Obstacle {
                        index: orig.index,
                        label: orig.label(),
                    });
                }
                if body <= 0.0 && hit.is_none() {
                    hit = Some(BodyContact::Obstacle {
                        index: orig.index,
                        label: orig.label(),
                    });
                }
            }
        }
        let wall = world.wall_clearance(pose);
        out.min_wall_m = out.min_wall_m.min(wall);
        if hit.is_none() && wall < 0.0 {
            hit = Some(BodyContact::Wall);
        }
        if let Some(h) = hit {
            out.colliding_poses += 1;
            if out.first_collision.is_none() {
                out.first_collision = Some((*t, h));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::MapConfig;

    fn world() -> World {
        let text = "
workspace: { x_min_m: 0, x_max_m: 1, y_min_m: 0, y_max_m: 0.5 }
vehicle: { length_m: 0.1, width_m: 0.02 }
start: { x_m: 0.15, y_m: 0.1, heading_deg: 0 }
goal: { x_m: 0.9, y_m: 0.1, heading_deg: 0 }
obstacles:
  - name: block
    vertices_m: [[0.4, 0.2], [0.6, 0.2], [0.6, 0.4], [0.4, 0.4]]
";
        let cfg: MapConfig = serde_yaml::from_str(text).unwrap();
        World::new(cfg.to_problem().unwrap(), 5e-5).unwrap()
    }

    #[test]
    fn clearance_of_a_straight_pass_below_the_block() {
        let w = world();
        // Centre line along y = 0.15 from x = 0.2 to 0.9: the block's bottom is at 0.2, so
        // the line is 0.05 m away and the body (half width 0.01) 0.04 m.
        let poses: Vec<(f64, Pose)> = (0..=70)
            .map(|k| {
                (
                    f64::from(k),
                    Pose::new(0.2 + 0.01 * f64::from(k), 0.15, 0.0),
                )
            })
            .collect();
        let c = actual_path_clearance(&w, &poses);
        assert!((c.min_line_m - 0.05).abs() < 1e-12, "{}", c.min_line_m);
        assert!((c.min_body_m - 0.04).abs() < 1e-12, "{}", c.min_body_m);
        assert!(!c.collided());
        assert_eq!(c.poses, 71);
        // The walls: the first tail (x = 0.1) and the last head (x = 0.9) are 0.1 m from the
        // left and right walls; the body's lower edge is 0.14 m above the bottom.
        assert!((c.min_wall_m - 0.1).abs() < 1e-12, "{}", c.min_wall_m);
        assert_eq!(
            c.nearest,
            Some(BodyContact::Obstacle {
                index: 0,
                label: "#0 'block'".into()
            })
        );
    }

    #[test]
    fn a_pass_through_the_block_is_a_collision_with_its_time() {
        let w = world();
        let poses: Vec<(f64, Pose)> = (0..=70)
            .map(|k| {
                (
                    0.5 * f64::from(k),
                    Pose::new(0.2 + 0.01 * f64::from(k), 0.195, 0.0),
                )
            })
            .collect();
        let c = actual_path_clearance(&w, &poses);
        // The body's top edge (0.205) reaches into the block (from y = 0.2) while the body
        // spans any of x = 0.4..0.6: touching counts, so from the head at x = 0.40 (t = 10 s)
        // to the tail at x = 0.60 (head at 0.70), 31 poses.
        let (t, what) = c.first_collision.clone().unwrap();
        assert_eq!(what.describe(), "obstacle #0 'block'");
        assert!((t - 10.0).abs() < 1e-12, "first collision at {t}");
        assert_eq!(c.min_body_m, 0.0);
        assert!((c.min_line_m - 0.005).abs() < 1e-12);
        assert_eq!(c.colliding_poses, 31);
    }
}
