//! The seed's greedy search on its own terms: it swims around an obstacle on the straight
//! line; without the look-ahead its one-step penalty (eq 7.3-7.5) cannot see far enough for
//! a vehicle with a turning limit; with the fallback disabled a dead end is reported, not
//! looped on.

use ipmc_plan::{
    plan, Fallback, MapConfig, ObstacleConfig, PlanError, PlannerConfig, PlannerKind, PoseConfig,
    TimingConfig, VehicleConfig, WorkspaceConfig, World,
};

fn map(obstacles: Vec<Vec<[f64; 2]>>, r_min: f64, lookahead: Option<f64>) -> MapConfig {
    MapConfig {
        description: None,
        workspace: WorkspaceConfig {
            x_min_m: 0.0,
            x_max_m: 1.2,
            y_min_m: -0.3,
            y_max_m: 0.3,
        },
        vehicle: VehicleConfig {
            length_m: Some(0.110),
            width_m: Some(0.014),
            envelope: None,
            min_turn_radius_m: Some(r_min),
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
            x_m: 1.1,
            y_m: 0.0,
            heading_deg: Some(0.0),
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
        planner: PlannerConfig {
            lookahead_m: lookahead,
            fallback: Fallback::None,
            ..PlannerConfig::default()
        },
        timing: TimingConfig::default(),
        tracking: Default::default(),
    }
}

#[test]
fn greedy_search_swims_around_a_block() {
    // A wedge across the straight line (tip just below it), faces at 19 deg to it, with the
    // Table 7.1 steps and the default turning radius and look-ahead.
    let m = map(
        vec![vec![
            [0.50, -0.02],
            [0.70, -0.09],
            [0.75, -0.02],
            [0.70, 0.05],
        ]],
        0.050,
        None,
    );
    let world = World::new(m.to_problem().unwrap(), m.planner.edge_error_m).unwrap();
    let r = plan(&world, &m.planner).unwrap();
    assert_eq!(r.path.planner, PlannerKind::Greedy);
    // It left the straight line to get past the block, and came back to the goal.
    let max_dev = r
        .path
        .samples
        .iter()
        .map(|s| s.pose.y_m.abs())
        .fold(0.0, f64::max);
    assert!(max_dev > 0.05, "{max_dev}");
    assert!(r.final_position_error_m <= 0.010);
}

#[test]
fn without_look_ahead_the_one_step_penalty_is_blind_to_turning_limits() {
    // The seed's pure method (look-ahead 0): the penalty of eq 7.3-7.5 only sees the next
    // pose, so with a bounded heading change the vehicle reaches the wedge before it can
    // turn, and the search reports the block instead of colliding.
    let m = map(
        vec![vec![
            [0.50, -0.02],
            [0.70, -0.09],
            [0.75, -0.02],
            [0.70, 0.05],
        ]],
        0.050,
        Some(0.0),
    );
    let world = World::new(m.to_problem().unwrap(), m.planner.edge_error_m).unwrap();
    match plan(&world, &m.planner) {
        Err(PlanError::NoPath { reason }) => assert!(reason.contains("blocked"), "{reason}"),
        other => panic!("expected a reported block, got {other:?}"),
    }
}

#[test]
fn dead_end_without_fallback_is_reported() {
    // A cup facing the start around the straight line: the vehicle cannot turn inside it.
    let cup = vec![
        [0.50, -0.12],
        [0.70, -0.12],
        [0.70, 0.12],
        [0.50, 0.12],
        [0.50, 0.09],
        [0.67, 0.09],
        [0.67, -0.09],
        [0.50, -0.09],
    ];
    let m = map(vec![cup], 0.050, None);
    let world = World::new(m.to_problem().unwrap(), m.planner.edge_error_m).unwrap();
    match plan(&world, &m.planner) {
        Err(PlanError::NoPath { reason }) => {
            assert!(reason.contains("greedy search"), "{reason}");
            assert!(reason.contains("fallback is disabled"), "{reason}");
        }
        other => panic!("expected a reported stall, got {other:?}"),
    }
}
