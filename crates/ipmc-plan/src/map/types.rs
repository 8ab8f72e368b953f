//! The validated planning problem (ch 7.1.1): a pose (centre of mass and heading), the
//! vehicle rectangle reduced to its line (R, w, R_min, margin), the workspace, the
//! original obstacles, start and goal. Built by [`MapConfig::to_problem`](super::MapConfig).

use super::limits::TurnLimits;
use crate::geometry::{unit, Vec2};
/// A vehicle pose: centre of mass and heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Centre-of-mass x (m).
    pub x_m: f64,
    /// Centre-of-mass y (m).
    pub y_m: f64,
    /// Heading (rad), from +x counter-clockwise.
    pub heading_rad: f64,
}

impl Pose {
    /// Creates a pose.
    pub fn new(x_m: f64, y_m: f64, heading_rad: f64) -> Self {
        Self {
            x_m,
            y_m,
            heading_rad,
        }
    }

    /// The centre of mass as a vector.
    pub fn com(&self) -> Vec2 {
        Vec2::new(self.x_m, self.y_m)
    }

    /// The unit heading vector.
    pub fn dir(&self) -> Vec2 {
        unit(self.heading_rad)
    }

    /// The tail point (x_k1, y_k1): `length_m` behind the centre of mass along the heading.
    pub fn tail(&self, length_m: f64) -> Vec2 {
        self.com() - self.dir() * length_m
    }
}

/// The vehicle as the planner sees it: a line of length R swept by a disk of radius w/2
/// (which encloses the R x w rectangle), and a turning limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Rectangle length R (m).
    pub length_m: f64,
    /// Rectangle width w (m).
    pub width_m: f64,
    /// Smallest turning radius of the centre of mass (m).
    pub min_turn_radius_m: f64,
    /// Extra clearance kept from obstacles and walls (m).
    pub safety_margin_m: f64,
}

impl Vehicle {
    /// Half the rectangle width (m).
    pub fn half_width_m(&self) -> f64 {
        0.5 * self.width_m
    }

    /// The obstacle dilation radius: half the width plus the safety margin (m).
    pub fn dilation_radius_m(&self) -> f64 {
        0.5 * self.width_m + self.safety_margin_m
    }

    /// Largest curvature of the centre-of-mass path (1/m).
    pub fn max_curvature_per_m(&self) -> f64 {
        1.0 / self.min_turn_radius_m
    }
}

/// The rectangular workspace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    /// Lower-left corner (m).
    pub min: Vec2,
    /// Upper-right corner (m).
    pub max: Vec2,
}

/// A validated obstacle: a simple polygon in counter-clockwise order.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Zero-based index in the map's `obstacles` list.
    pub index: usize,
    /// Optional name from the map.
    pub name: Option<String>,
    /// Counter-clockwise outline vertices (m).
    pub vertices: Vec<Vec2>,
}

impl Obstacle {
    /// `#index` or `#index 'name'`, as used in messages.
    pub fn label(&self) -> String {
        obstacle_label(self.index, self.name.as_deref())
    }
}

pub(crate) fn obstacle_label(index: usize, name: Option<&str>) -> String {
    match name {
        Some(n) => format!("#{index} '{n}'"),
        None => format!("#{index}"),
    }
}

/// A validated planning problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Workspace bounds.
    pub workspace: Workspace,
    /// Vehicle geometry and turning limit.
    pub vehicle: Vehicle,
    /// The manoeuvring envelope, when known (the use fraction applied).
    pub turn_limits: Option<TurnLimits>,
    /// Start pose.
    pub start: Pose,
    /// Goal pose.
    pub goal: Pose,
    /// Original (not expanded) obstacles.
    pub obstacles: Vec<Obstacle>,
}
