//! The planning pipeline: the seed's greedy search first; if it stalls, is blocked or
//! misses the goal heading, the hybrid-A* fallback; every result verified with parry2d
//! before it is returned, with the measures a tank experiment needs (length, clearance
//! to the original obstacles, final errors, planning time, which planner made it).

use std::time::{Duration, Instant};

use crate::error::PlanError;
use crate::geometry::wrap_angle;
use crate::map::{Fallback, LatticeConfig, MapConfig, PlannerConfig};
use crate::path::Path;
use crate::search::{greedy_search, hybrid_astar, GreedyOutcome};
use crate::verify::verify_path;
use crate::world::World;

/// A verified plan and its measures.
#[derive(Debug, Clone)]
pub struct PlanReport {
    /// The verified path.
    pub path: Path,
    /// How the greedy search ended (also when the fallback produced the path).
    pub greedy_outcome: GreedyOutcome,
    /// Greedy steps taken.
    pub greedy_steps: usize,
    /// Why the fallback ran, if it did.
    pub fallback_reason: Option<String>,
    /// The greedy search's (unverified, partial) path when the fallback produced the
    /// result, to show where the greedy search stalled.
    pub greedy_attempt: Option<Path>,
    /// Wall-clock planning time, verification included.
    pub planning_time: Duration,
    /// Smallest distance between the vehicle rectangle at any sample and any original
    /// obstacle (m; infinite with no obstacles).
    pub clearance_m: f64,
    /// Smallest distance between the vehicle rectangle and the tank wall (m).
    pub wall_clearance_m: f64,
    /// Distance from the final centre of mass to the goal (m).
    pub final_position_error_m: f64,
    /// Final heading error (rad, wrapped, signed: final minus goal).
    pub final_heading_error_rad: f64,
    /// Largest curvature along the path (1/m).
    pub max_curvature_per_m: f64,
}

/// Builds the world from a map and plans on it.
pub fn plan_map(map: &MapConfig) -> Result<(World, PlanReport), PlanError> {
    let problem = map.to_problem()?;
    let world = World::new(problem, map.planner.edge_error_m)?;
    let report = plan(&world, &map.planner)?;
    Ok((world, report))
}

/// Plans on `world` with `cfg`.
pub fn plan(world: &World, cfg: &PlannerConfig) -> Result<PlanReport, PlanError> {
    let t0 = Instant::now();
    let greedy = greedy_search(world, cfg);
    let mut fallback_reason = None;
    let mut path = None;
    if greedy.outcome == GreedyOutcome::Reached {
        match verify_path(world, &greedy.path) {
            Ok(()) => path = Some(greedy.path.clone()),
            Err(e) => fallback_reason = Some(format!("the greedy path failed verification ({e})")),
        }
    } else {
        fallback_reason = Some(format!("the greedy search {}", greedy.outcome.describe()));
    }
    if path.is_none() {
        let why = fallback_reason.clone().unwrap_or_default();
        if cfg.fallback == Fallback::None {
            return Err(PlanError::NoPath {
                reason: format!("{why}; the fallback is disabled (planner.fallback: none)"),
            });
        }
        // Coarse lattice first; a path it finds is verified like any other.
        let coarse = cfg.lattice.coarse_first.then(|| LatticeConfig {
            cell_m: 2.0 * cfg.lattice.cell_m,
            primitive_length_m: 2.0 * cfg.lattice.primitive_length_m,
            max_expansions: cfg.lattice.max_expansions / 10,
            ..cfg.lattice.clone()
        });
        let coarse_path = coarse
            .and_then(|lat| hybrid_astar(world, &lat, cfg.step_m).ok())
            .filter(|p| verify_path(world, p).is_ok());
        match coarse_path.map_or_else(|| hybrid_astar(world, &cfg.lattice, cfg.step_m), Ok) {
            Ok(p) => {
                verify_path(world, &p)?;
                path = Some(p);
            }
            Err(f) => {
                return Err(PlanError::NoPath {
                    reason: format!("{why}; {}", f.describe()),
                })
            }
        }
    }
    let path = path.ok_or_else(|| PlanError::NoPath {
        reason: "no planner produced a path".into(),
    })?;
    let planning_time = t0.elapsed();
    let goal = world.problem.goal;
    let end = path.end();
    // The planned body's clearance, swept over the head's lead and wobble when known.
    let ranges = world.path_yaw_ranges(&path);
    let start_range = crate::map::yaw_range(world.head_lead(), &Default::default(), 0.0, [0.0; 2]);
    let clearance_m = path
        .samples
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let yaw = if k == 0 { start_range } else { ranges[k - 1] };
            world.clearance_yaw(&s.pose, yaw)
        })
        .fold(f64::INFINITY, f64::min);
    let wall_clearance_m = path
        .samples
        .iter()
        .map(|s| world.wall_clearance(&s.pose))
        .fold(f64::INFINITY, f64::min);
    let greedy_attempt = (path.planner != crate::PlannerKind::Greedy).then(|| greedy.path.clone());
    Ok(PlanReport {
        greedy_attempt,
        greedy_outcome: greedy.outcome,
        greedy_steps: greedy.steps,
        fallback_reason: if path.planner == crate::PlannerKind::Greedy {
            None
        } else {
            fallback_reason
        },
        planning_time,
        clearance_m,
        wall_clearance_m,
        final_position_error_m: (end.com() - goal.com()).length(),
        final_heading_error_rad: wrap_angle(end.heading_rad - goal.heading_rad),
        max_curvature_per_m: path.max_curvature(),
        path,
    })
}
