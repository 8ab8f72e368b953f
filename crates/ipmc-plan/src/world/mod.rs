//! The configuration space of ch 7.1.1: the vehicle shrunk to a line of length R while
//! every obstacle (and the tank wall) is grown by half the vehicle width. The growth is
//! the exact Minkowski sum with a disk, held as parry2d round convex shapes; the
//! polygonal edges that the penalty of eq 7.3-7.4 needs come from an outer polygonal
//! approximation with a stated error bound.

mod collision;
mod dilation;

pub use collision::{Hit, SweptStep};
pub use dilation::{dilate_convex, ExpandedObstacle, ExpandedPart};

use crate::error::PlanError;
use crate::geometry::Vec2;
use crate::map::{Pose, Problem, Workspace};

/// The expanded workspace the planners search in.
#[derive(Debug, Clone)]
pub struct World {
    /// The validated problem (original obstacles included).
    pub problem: Problem,
    /// Obstacles grown by half the vehicle width, in the map's order.
    pub obstacles: Vec<ExpandedObstacle>,
    /// The region the vehicle line must stay in: the workspace shrunk by half the width.
    pub free_box: Workspace,
    /// Largest distance between a polygonal edge and the exact rounded boundary (m).
    pub edge_error_m: f64,
}

impl World {
    /// Builds the expanded world and checks that the start and goal placements are free.
    pub fn new(problem: Problem, edge_error_m: f64) -> Result<Self, PlanError> {
        let r = problem.vehicle.dilation_radius_m();
        let obstacles = problem
            .obstacles
            .iter()
            .map(|o| ExpandedObstacle::new(o, r, edge_error_m))
            .collect::<Result<Vec<_>, _>>()?;
        let ws = problem.workspace;
        let free_box = Workspace {
            min: ws.min + Vec2::splat(r),
            max: ws.max - Vec2::splat(r),
        };
        if free_box.max.x <= free_box.min.x || free_box.max.y <= free_box.min.y {
            return Err(PlanError::config(
                "workspace",
                format!(
                    "narrower than the vehicle width {} m",
                    problem.vehicle.width_m
                ),
                "enlarge the workspace",
            ));
        }
        let world = Self {
            problem,
            obstacles,
            free_box,
            edge_error_m,
        };
        world.check_placement("start", &world.problem.start)?;
        world.check_placement("goal", &world.problem.goal)?;
        Ok(world)
    }

    /// The head's lead over its course, when the envelope gives one: the searches, the
    /// verification and the clearance report sweep the body over it.
    pub fn head_lead(&self) -> Option<&crate::map::HeadLead> {
        self.problem
            .turn_limits
            .as_ref()
            .and_then(|t| t.head_lead.as_ref())
    }

    /// The hold rule in path-length units, when the envelope gives one: the searches
    /// drop the pieces that hold a course offset longer than the vehicle can.
    pub fn held(&self) -> Option<&crate::map::HeldModel> {
        self.problem
            .turn_limits
            .as_ref()
            .and_then(|t| t.held.as_ref())
    }

    /// The yaw range of every step of `path` (the lead entering it and the step's own,
    /// and the lead held at the step's held course offsets, recomputed with the searches'
    /// catch-up), and the range at every sample (that of the step ending there; the
    /// start's with no lead but the wobble).
    pub fn path_yaw_ranges(&self, path: &crate::Path) -> Vec<crate::map::YawRange> {
        use crate::map::{advance_lead, yaw_range, LeadState};
        let lead = self.head_lead();
        let held = self.held();
        let mut st = LeadState::default();
        let mut offset = 0.0;
        let mut out = Vec::with_capacity(path.samples.len().saturating_sub(1));
        for w in path.samples.windows(2) {
            let ds = w[1].s_m - w[0].s_m;
            let dth = crate::geometry::wrap_angle(w[1].pose.heading_rad - w[0].pose.heading_rad);
            let kappa = if ds > 0.0 { dth / ds } else { 0.0 };
            let next = held.map_or(0.0, |m| m.offset_after(offset, dth, ds));
            out.push(yaw_range(lead, &st, kappa, [offset, next]));
            st = advance_lead(lead, &st, kappa, ds);
            offset = next;
        }
        out
    }

    fn check_placement(&self, which: &'static str, pose: &Pose) -> Result<(), PlanError> {
        let v = self.problem.vehicle;
        let err = |problem: String, fix: String| PlanError::Pose {
            which,
            x_m: pose.x_m,
            y_m: pose.y_m,
            heading_deg: pose.heading_rad.to_degrees(),
            problem,
            fix,
        };
        match self.pose_hit(pose) {
            None => Ok(()),
            Some(Hit::Wall) => {
                let t = pose.tail(v.length_m);
                Err(err(
                    format!(
                        "the vehicle (centre of mass to tail at ({:.4}, {:.4}) m, half width plus margin {} m) reaches outside the workspace",
                        t.x, t.y, v.dilation_radius_m()
                    ),
                    format!(
                        "move the {which} at least {} m inside the walls, counting the {} m body behind the centre of mass",
                        v.dilation_radius_m(),
                        v.length_m
                    ),
                ))
            }
            Some(Hit::Obstacle(i)) => {
                let o = &self.obstacles[i];
                let inside_original = o.original_contains(pose.com());
                Err(err(
                    format!(
                        "the vehicle {} obstacle {} (grown by the half width plus margin, {} m)",
                        if inside_original {
                            "lies inside"
                        } else {
                            "overlaps"
                        },
                        o.label,
                        v.dilation_radius_m()
                    ),
                    format!(
                        "move the {which} or obstacle {} so that the {} m x {} m vehicle clears it",
                        o.label, v.length_m, v.width_m
                    ),
                ))
            }
        }
    }
}
