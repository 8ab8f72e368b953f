//! A planned path: centre-of-mass poses sampled along the arc length, which planner made
//! it, and the forward-feasibility check (no reversal, curvature never above 1/R_min).

use crate::geometry::wrap_angle;
use crate::map::Pose;

/// Which planner produced a path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerKind {
    /// The seed's greedy angular search (ch 7.1.2, eq 7.1-7.6).
    Greedy,
    /// The hybrid-A* fallback on forward arcs with a Dubins final shot.
    HybridAStar,
}

impl PlannerKind {
    /// A short name for reports and CSV comments.
    pub fn name(&self) -> &'static str {
        match self {
            PlannerKind::Greedy => "greedy angular search (seed ch 7, eq 7.1-7.6)",
            PlannerKind::HybridAStar => "hybrid A* fallback (forward arcs + Dubins shot)",
        }
    }
}

/// One path sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSample {
    /// Vehicle pose.
    pub pose: Pose,
    /// Arc length from the start (m).
    pub s_m: f64,
}

/// A planned path from the start pose to (near) the goal pose.
#[derive(Debug, Clone)]
pub struct Path {
    /// Samples, the first at the start pose.
    pub samples: Vec<PathSample>,
    /// The planner that produced it.
    pub planner: PlannerKind,
}

/// Why a path is not forward-feasible.
#[derive(Debug, Clone, PartialEq)]
pub enum Infeasibility {
    /// Arc length does not increase between samples `k` and `k + 1`.
    NoProgress(usize),
    /// The displacement from `k` to `k + 1` points backwards relative to a heading.
    Reversal(usize),
    /// Curvature between `k` and `k + 1` exceeds the limit (value in 1/m).
    TooSharp(usize, f64),
}

impl Path {
    /// Total arc length (m).
    pub fn length_m(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.s_m)
    }

    /// The last pose.
    pub fn end(&self) -> Pose {
        self.samples
            .last()
            .map_or(Pose::new(0.0, 0.0, 0.0), |s| s.pose)
    }

    /// Checks forward motion and the curvature limit `max_curvature` (1/m), allowing a
    /// relative rounding slack of 1e-9.
    pub fn check_feasible(&self, max_curvature: f64) -> Result<(), Infeasibility> {
        for k in 0..self.samples.len().saturating_sub(1) {
            let (a, b) = (&self.samples[k], &self.samples[k + 1]);
            let ds = b.s_m - a.s_m;
            if ds <= 0.0 {
                return Err(Infeasibility::NoProgress(k));
            }
            let d = b.pose.com() - a.pose.com();
            if d.dot(a.pose.dir()) <= 0.0 || d.dot(b.pose.dir()) <= 0.0 {
                return Err(Infeasibility::Reversal(k));
            }
            let kappa = wrap_angle(b.pose.heading_rad - a.pose.heading_rad).abs() / ds;
            if kappa > max_curvature * (1.0 + 1e-9) {
                return Err(Infeasibility::TooSharp(k, kappa));
            }
        }
        Ok(())
    }

    /// Largest curvature |d heading / ds| over the path (1/m).
    pub fn max_curvature(&self) -> f64 {
        self.samples
            .windows(2)
            .map(|w| {
                wrap_angle(w[1].pose.heading_rad - w[0].pose.heading_rad).abs()
                    / (w[1].s_m - w[0].s_m)
            })
            .fold(0.0, f64::max)
    }
}
