//! The shipped maps in scenarios/maps/ plan as documented: the Table 7.1 example by the
//! seed's greedy search within the stated tolerances, the hard maps by the fallback, the
//! unreachable one reported within a bounded time.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use ipmc_plan::{discretize, plan_map, verify_path, MapConfig, PlanError, PlannerKind};

fn load(name: &str) -> MapConfig {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/maps")
        .join(name);
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_yaml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn table_7_1_lower_corner_is_planned_by_the_greedy_search_within_tolerance() {
    // The variant whose third obstacle's top corner is 20 mm lower: the greedy search gets
    // through it with the default 5 mm margin (on table-7-1.yaml it is blocked, below).
    let map = load("table-7-1-lower-corner.yaml");
    // Table 7.1 values are what the file holds.
    let v = map.to_problem().unwrap().vehicle;
    assert_eq!((v.length_m, v.width_m), (0.110, 0.014));
    assert_eq!(
        (map.planner.w1, map.planner.w2, map.planner.w3),
        (100.0, 10.0, 1.0)
    );
    assert_eq!(
        (map.planner.near_goal_distance_m, map.planner.step_m),
        (0.075, 0.005)
    );
    let (world, r) = plan_map(&map).unwrap();
    assert_eq!(
        r.path.planner,
        PlannerKind::Greedy,
        "{:?}",
        r.fallback_reason
    );
    // Stated tolerances: centre of mass within 0.010 m of the goal, heading within 5 deg.
    assert!(
        r.final_position_error_m <= 0.010,
        "{}",
        r.final_position_error_m
    );
    assert!(
        r.final_heading_error_rad.abs() <= 5f64.to_radians(),
        "{}",
        r.final_heading_error_rad.to_degrees()
    );
    // Independent re-verification, forward motion and the turning limit.
    verify_path(&world, &r.path).unwrap();
    assert!(r.max_curvature_per_m <= 1.0 / 0.050 * (1.0 + 1e-9));
    // The rectangle never overlaps an original obstacle.
    assert!(r.clearance_m >= 0.0);
    // Longer than the straight line, but not by much (the obstacles only deflect it).
    let straight = ((1.40f64 - 0.110).powi(2) + (0.260f64 - 0.040).powi(2)).sqrt();
    assert!(r.path.length_m() > straight && r.path.length_m() < 1.15 * straight);
    // Every greedy step advances exactly Delta R = 0.005 m.
    for w in r.path.samples.windows(2) {
        assert!(((w[1].pose.com() - w[0].pose.com()).length() - 0.005).abs() < 1e-12);
    }
}

#[test]
fn table_7_1_references_cover_300_s_within_the_reachable_speeds() {
    let map = load("table-7-1-lower-corner.yaml");
    let (_, r) = plan_map(&map).unwrap();
    let refs = discretize(&r.path, &map.timing).unwrap();
    assert_eq!(refs.len(), 601); // 0 to 300 s every 0.5 s
    assert_eq!(refs[0].t_s, 0.0);
    assert!((refs[0].x_ref_m - 0.110).abs() < 1e-12 && (refs[0].y_ref_m - 0.040).abs() < 1e-12);
    let last = refs[refs.len() - 1];
    assert_eq!(last.t_s, 300.0);
    let end = r.path.end();
    assert!((last.x_ref_m - end.x_m).abs() < 1e-9 && (last.y_ref_m - end.y_m).abs() < 1e-9);
    for x in &refs {
        assert!(x.speed_ref_mps >= 1.86e-3 * (1.0 - 1e-12) && x.speed_ref_mps <= 10.6e-3);
    }
    // Steady most of the way (fig 7.5(a)): the middle 80 % runs at one cruise speed equal to
    // (L - v_min t_r) / (T - t_r) with t_r = 30 s.
    let cruise = (r.path.length_m() - 1.86e-3 * 30.0) / 270.0;
    for x in refs.iter().filter(|x| x.t_s >= 30.0 && x.t_s <= 270.0) {
        assert!((x.speed_ref_mps - cruise).abs() < 1e-12);
    }
    // Positions advance by speed x dt (trapezoidal, exact for the piecewise-linear profile).
    let mut s = 0.0;
    for w in refs.windows(2) {
        s += 0.5 * (w[0].speed_ref_mps + w[1].speed_ref_mps) * (w[1].t_s - w[0].t_s);
    }
    assert!((s - r.path.length_m()).abs() < 1e-9);
}

fn assert_exact_goal(name: &str) -> ipmc_plan::PlanReport {
    let map = load(name);
    let (world, r) = plan_map(&map).unwrap_or_else(|e| panic!("{name}: {e}"));
    verify_path(&world, &r.path).unwrap();
    assert!(
        r.final_position_error_m <= map.planner.goal_tolerance_m,
        "{name}"
    );
    assert!(
        r.final_heading_error_rad.abs() <= map.planner.goal_heading_tolerance_deg.to_radians(),
        "{name}"
    );
    r
}

#[test]
fn narrow_gap_dead_end_and_table_7_1_with_the_margin_fall_back_and_land_exactly() {
    // table-7-1.yaml: with the default 5 mm margin the greedy search is blocked at the
    // third obstacle's top corner (1.235, 0.311) m; the fallback keeps the margin.
    for name in ["narrow-gap.yaml", "dead-end.yaml", "table-7-1.yaml"] {
        let r = assert_exact_goal(name);
        assert_eq!(r.path.planner, PlannerKind::HybridAStar, "{name}");
        assert!(
            r.fallback_reason
                .as_deref()
                .unwrap_or("")
                .contains("greedy"),
            "{name}"
        );
        assert!(r.clearance_m >= 0.005 - 1e-9, "{name}: {}", r.clearance_m);
        // The Dubins shot lands on the goal pose itself.
        assert!(
            r.final_position_error_m < 1e-9 && r.final_heading_error_rad.abs() < 1e-9,
            "{name}"
        );
    }
}

#[test]
fn scattered_obstacle_maps_are_planned() {
    for name in ["obstacles-50.yaml", "obstacles-100.yaml"] {
        let map = load(name);
        assert!(map.obstacles.len() >= 50);
        assert_exact_goal(name);
    }
}

#[test]
fn unreachable_goal_is_reported_quickly() {
    let map = load("unreachable.yaml");
    let t0 = Instant::now();
    match plan_map(&map) {
        Err(PlanError::NoPath { reason }) => assert!(reason.contains("not connected"), "{reason}"),
        other => panic!("expected no path, got {other:?}"),
    }
    assert!(t0.elapsed() < Duration::from_secs(5));
}
