//! Property tests on random maps: every returned path is collision-free (independent
//! parry2d re-verification) and forward-feasible (no reversal, curvature never above
//! 1/R_min); when a free corridor guarantees reachability the goal is reached within the
//! tolerances; an enclosed goal is reported as unreachable within a bounded time.

use std::time::{Duration, Instant};

use ipmc_plan::{
    plan, verify_path, MapConfig, ObstacleConfig, PlanError, PlannerConfig, PoseConfig,
    TimingConfig, VehicleConfig, WorkspaceConfig, World,
};
use proptest::prelude::*;

fn base(goal_y: f64, goal_heading_deg: f64, obstacles: Vec<Vec<[f64; 2]>>) -> MapConfig {
    MapConfig {
        description: None,
        workspace: WorkspaceConfig {
            x_min_m: 0.0,
            x_max_m: 1.2,
            y_min_m: -0.4,
            y_max_m: 0.4,
        },
        vehicle: VehicleConfig {
            length_m: Some(0.110),
            width_m: Some(0.014),
            envelope: None,
            min_turn_radius_m: Some(0.050),
            safety_margin_m: 0.0,
            turn_limits: None,
        },
        start: PoseConfig {
            x_m: 0.15,
            y_m: 0.0,
            heading_deg: Some(0.0),
            heading_rad: None,
        },
        goal: PoseConfig {
            x_m: 1.0,
            y_m: goal_y,
            heading_deg: Some(goal_heading_deg),
            heading_rad: None,
        },
        obstacles: obstacles
            .into_iter()
            .map(|v| ObstacleConfig {
                name: None,
                vertices_m: v,
                holes_m: None,
            })
            .collect(),
        planner: PlannerConfig::default(),
        timing: TimingConfig::default(),
        tracking: Default::default(),
    }
}

/// A random convex-ish polygon (3 to 6 vertices on a jittered circle).
fn polygon() -> impl Strategy<Value = Vec<[f64; 2]>> {
    (
        0.30f64..0.90,
        -0.35f64..0.35,
        0.015f64..0.06,
        3usize..7,
        0.0f64..std::f64::consts::TAU,
    )
        .prop_map(|(cx, cy, r, k, a0)| {
            (0..k)
                .map(|j| {
                    let a = a0 + std::f64::consts::TAU * j as f64 / k as f64;
                    [cx + r * a.cos(), cy + r * a.sin()]
                })
                .collect()
        })
}

fn check_path(world: &World, r: &ipmc_plan::PlanReport) -> Result<(), TestCaseError> {
    prop_assert!(verify_path(world, &r.path).is_ok());
    let kmax = world.problem.vehicle.max_curvature_per_m();
    prop_assert!(r.path.check_feasible(kmax).is_ok());
    prop_assert!(r.max_curvature_per_m <= kmax * (1.0 + 1e-9));
    for w in r.path.samples.windows(2) {
        let d = w[1].pose.com() - w[0].pose.com();
        prop_assert!(d.dot(w[0].pose.dir()) > 0.0 && d.dot(w[1].pose.dir()) > 0.0);
    }
    prop_assert!(r.final_position_error_m <= 0.010 + 1e-12);
    prop_assert!(r.final_heading_error_rad.abs() <= 5f64.to_radians() + 1e-12);
    prop_assert!(r.clearance_m >= 0.0);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Obstacles anywhere: either a verified, feasible path reaching the goal, or a
    /// reported failure, always within a bounded time.
    #[test]
    fn any_returned_path_is_verified_and_feasible(
        obstacles in prop::collection::vec(polygon(), 0..8),
        goal_y in -0.25f64..0.25,
        goal_heading in -90f64..90.0,
    ) {
        let map = base(goal_y, goal_heading, obstacles);
        let Ok(problem) = map.to_problem() else { return Ok(()) };
        // Start or goal inside a random obstacle is a map error, not a planning case.
        let Ok(world) = World::new(problem, map.planner.edge_error_m) else { return Ok(()) };
        let t0 = Instant::now();
        match plan(&world, &map.planner) {
            Ok(r) => check_path(&world, &r)?,
            Err(PlanError::NoPath { .. }) => {}
            Err(e) => return Err(TestCaseError::fail(format!("unexpected error {e}"))),
        }
        prop_assert!(t0.elapsed() < Duration::from_secs(20));
    }

    /// Obstacles only outside a free band 0.30 m wide around y = 0 (room for any Dubins
    /// manoeuvre of radius 0.05 m with the 0.11 m body): the goal is reachable, so it
    /// must be reached.
    #[test]
    fn reachable_goals_are_reached(
        obstacles in prop::collection::vec(polygon(), 0..10),
        goal_y in -0.05f64..0.05,
        goal_heading in -45f64..45.0,
    ) {
        let kept: Vec<Vec<[f64; 2]>> = obstacles
            .into_iter()
            .filter(|p| p.iter().all(|v| v[1].abs() > 0.15))
            .collect();
        let map = base(goal_y, goal_heading, kept);
        let world = World::new(map.to_problem().unwrap(), map.planner.edge_error_m).unwrap();
        let r = plan(&world, &map.planner);
        prop_assert!(r.is_ok(), "{:?}", r.err());
        check_path(&world, &r.unwrap())?;
    }

    /// A goal enclosed by a pen of walls of random size is reported unreachable quickly.
    #[test]
    fn enclosed_goals_are_reported_unreachable(
        half_w in 0.10f64..0.18,
        half_h in 0.10f64..0.18,
        thick in 0.01f64..0.03,
    ) {
        let (cx, cy) = (1.0, 0.0);
        let rect = |x0: f64, y0: f64, x1: f64, y1: f64| vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        let walls = vec![
            rect(cx - half_w - thick, cy - half_h - thick, cx - half_w, cy + half_h + thick),
            rect(cx + half_w, cy - half_h - thick, cx + half_w + thick, cy + half_h + thick),
            rect(cx - half_w, cy - half_h - thick, cx + half_w, cy - half_h),
            rect(cx - half_w, cy + half_h, cx + half_w, cy + half_h + thick),
        ];
        let mut map = base(0.0, 0.0, walls);
        map.goal.x_m = cx + 0.05;
        let world = World::new(map.to_problem().unwrap(), map.planner.edge_error_m).unwrap();
        let t0 = Instant::now();
        let r = plan(&world, &map.planner);
        prop_assert!(matches!(r, Err(PlanError::NoPath { .. })), "{:?}", r.map(|x| x.path.length_m()));
        prop_assert!(t0.elapsed() < Duration::from_secs(5));
    }
}
