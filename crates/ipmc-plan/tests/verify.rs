//! The verification refuses what the planners must never output: a path through an
//! obstacle, a turn that sweeps the tail through an obstacle between two samples (both
//! samples free), backward motion and curvature above 1/R_min.

use ipmc_plan::{
    verify_path, MapConfig, ObstacleConfig, Path, PathSample, PlanError, PlannerConfig,
    PlannerKind, Pose, PoseConfig, TimingConfig, VehicleConfig, WorkspaceConfig, World,
};

fn world(obstacle: Vec<[f64; 2]>, width_m: f64, r_min: f64) -> World {
    let m = MapConfig {
        description: None,
        workspace: WorkspaceConfig {
            x_min_m: -0.3,
            x_max_m: 0.6,
            y_min_m: -0.3,
            y_max_m: 0.3,
        },
        vehicle: VehicleConfig {
            length_m: Some(0.110),
            width_m: Some(width_m),
            envelope: None,
            min_turn_radius_m: Some(r_min),
            safety_margin_m: 0.0,
            turn_limits: None,
        },
        start: PoseConfig {
            x_m: 0.0,
            y_m: 0.0,
            heading_deg: Some(0.0),
            heading_rad: None,
        },
        goal: PoseConfig {
            x_m: 0.5,
            y_m: 0.0,
            heading_deg: Some(0.0),
            heading_rad: None,
        },
        obstacles: vec![ObstacleConfig {
            name: Some("dot".into()),
            vertices_m: obstacle,
            holes_m: None,
        }],
        planner: PlannerConfig::default(),
        timing: TimingConfig::default(),
        tracking: Default::default(),
    };
    World::new(m.to_problem().unwrap(), m.planner.edge_error_m).unwrap()
}

fn path(poses: &[(f64, f64, f64)]) -> Path {
    let mut s = 0.0;
    let mut samples = Vec::new();
    for (k, &(x, y, h)) in poses.iter().enumerate() {
        if k > 0 {
            let (px, py, _) = poses[k - 1];
            s += ((x - px).powi(2) + (y - py).powi(2)).sqrt();
        }
        samples.push(PathSample {
            pose: Pose::new(x, y, h),
            s_m: s,
        });
    }
    Path {
        samples,
        planner: PlannerKind::Greedy,
    }
}

fn tri(cx: f64, cy: f64, h: f64) -> Vec<[f64; 2]> {
    vec![[cx - h, cy - h], [cx + h, cy - h], [cx, cy + h]]
}

#[test]
fn straight_through_an_obstacle_is_refused_and_named() {
    let w = world(tri(0.3, 0.0, 0.02), 0.014, 0.05);
    let p = path(
        &(0..=100)
            .map(|k| (k as f64 * 0.005, 0.0, 0.0))
            .collect::<Vec<_>>(),
    );
    let e = verify_path(&w, &p).unwrap_err().to_string();
    assert!(e.contains("obstacle #0 'dot'"), "{e}");
}

#[test]
fn a_tail_sweep_between_free_samples_is_caught() {
    // Turning 20 deg over one 5 mm step: the tail swings through a 1 mm speck that lies
    // 10 deg off both sample lines, 0.1 m behind the centre of mass.
    let a = 10f64.to_radians();
    let speck = tri(-0.1 * a.cos(), -0.1 * a.sin(), 0.0005);
    let w = world(speck, 0.002, 0.01);
    let h1 = 20f64.to_radians();
    let p = path(&[
        (0.0, 0.0, 0.0),
        (0.005 * (h1 / 2.0).cos(), 0.005 * (h1 / 2.0).sin(), h1),
    ]);
    assert!(w.pose_hit(&p.samples[0].pose).is_none());
    assert!(w.pose_hit(&p.samples[1].pose).is_none());
    match verify_path(&w, &p) {
        Err(PlanError::Verification { sample, problem }) => {
            assert_eq!(sample, 0);
            assert!(problem.contains("between samples 0 and 1"), "{problem}");
        }
        other => panic!("expected the sweep to be caught, got {other:?}"),
    }
}

#[test]
fn reversal_and_sharp_turns_are_refused() {
    let w = world(tri(0.4, 0.2, 0.01), 0.014, 0.05);
    // Backwards: the centre of mass moves against the heading.
    let back = path(&[(0.0, 0.0, 0.0), (0.01, 0.0, 0.0), (0.005, 0.0, 0.0)]);
    let back = Path {
        samples: vec![
            back.samples[0],
            back.samples[1],
            PathSample {
                pose: back.samples[2].pose,
                s_m: 0.015,
            },
        ],
        ..back
    };
    let e = verify_path(&w, &back).unwrap_err().to_string();
    assert!(e.contains("backwards"), "{e}");
    // 30 deg over 5 mm is a radius of 9.5 mm, far below R_min = 50 mm.
    let h = 30f64.to_radians();
    let sharp = path(&[
        (0.0, 0.0, 0.0),
        (0.005 * (h / 2.0).cos(), 0.005 * (h / 2.0).sin(), h),
    ]);
    let e = verify_path(&w, &sharp).unwrap_err().to_string();
    assert!(e.contains("curvature"), "{e}");
}
