//! Verification of a finished path with parry2d, independent of the planner that made it:
//! every sample's vehicle line and every swept step between samples must be free of the
//! exact grown obstacles and inside the shrunk workspace, and the motion must be forward
//! with curvature never above 1/R_min. A path that fails is never written.

use crate::error::PlanError;
use crate::path::{Infeasibility, Path};
use crate::world::{Hit, World};

fn hit_text(world: &World, hit: Hit) -> String {
    match hit {
        Hit::Wall => "the vehicle reaches outside the workspace".into(),
        Hit::Obstacle(i) => format!("the vehicle touches obstacle {}", world.obstacles[i].label),
    }
}

/// Checks `path` against `world`; `Ok` means it is collision-free and forward-feasible.
pub fn verify_path(world: &World, path: &Path) -> Result<(), PlanError> {
    let Some(first) = path.samples.first() else {
        return Err(PlanError::Verification {
            sample: 0,
            problem: "the path is empty".into(),
        });
    };
    let start = world.problem.start;
    if (first.pose.com() - start.com()).length() > 1e-9
        || crate::geometry::wrap_angle(first.pose.heading_rad - start.heading_rad).abs() > 1e-9
    {
        return Err(PlanError::Verification {
            sample: 0,
            problem: "the path does not begin at the start pose".into(),
        });
    }
    // The body's yaw over each step: along the tangent, or swept over the head's lead
    // and wobble when the envelope gives them (the same ranges the searches tested).
    let ranges = world.path_yaw_ranges(path);
    let start_range = crate::map::yaw_range(world.head_lead(), &Default::default(), 0.0, [0.0; 2]);
    for (k, s) in path.samples.iter().enumerate() {
        let yaw = if k == 0 { start_range } else { ranges[k - 1] };
        if let Some(hit) = world.pose_hit_yaw(&s.pose, yaw) {
            return Err(PlanError::Verification {
                sample: k,
                problem: hit_text(world, hit),
            });
        }
    }
    for k in 0..path.samples.len().saturating_sub(1) {
        let (a, b) = (&path.samples[k], &path.samples[k + 1]);
        if let Some(hit) = world.step_hit_yaw(&a.pose, &b.pose, b.s_m - a.s_m, ranges[k]) {
            return Err(PlanError::Verification {
                sample: k,
                problem: format!(
                    "between samples {k} and {}: {}",
                    k + 1,
                    hit_text(world, hit)
                ),
            });
        }
    }
    let kmax = world.problem.vehicle.max_curvature_per_m();
    path.check_feasible(kmax).map_err(|e| match e {
        Infeasibility::NoProgress(k) => PlanError::Verification {
            sample: k,
            problem: "arc length does not increase".into(),
        },
        Infeasibility::Reversal(k) => PlanError::Verification {
            sample: k,
            problem: "the vehicle would swim backwards".into(),
        },
        Infeasibility::TooSharp(k, kappa) => PlanError::Verification {
            sample: k,
            problem: format!("curvature {kappa:.2} 1/m exceeds 1/R_min = {kmax:.2} 1/m"),
        },
    })
}
