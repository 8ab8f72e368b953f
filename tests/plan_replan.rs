//! Issue 13, item 3: `ipmc plan --track --replan` plans again from the actual pose when the
//! vehicle is off the path. The disturbance is a start pose 30 mm beside the map's start
//! (`--track-start`, a vehicle put in the tank by hand a little off): on the narrow-gap
//! map the line-of-sight law alone swings onto the path too late, slides along the wall
//! and never reaches the gap; with `--replan` one new path from the actual start pose
//! takes it through the gap to the goal.

use crate::util::{ipmc, repo_root};

fn map_path(name: &str) -> String {
    repo_root()
        .join("scenarios/maps")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn run(replan: bool) -> String {
    let mut cmd = ipmc();
    cmd.args([
        "plan",
        &map_path("narrow-gap.yaml"),
        "--track",
        "--track-start",
        "0.15,0.03,0",
    ]);
    if replan {
        cmd.arg("--replan");
    }
    let out = crate::util::run(&mut cmd, true);
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn replanning_from_an_offset_start_recovers_the_narrow_gap() {
    // Measured (fin damping off, K_u x 0.0567, the hold rule): without --replan 0.62 m
    // short of the goal (0.27 of 0.92 m along the path); with it one replan at t = 0 and
    // the goal reached 2.7 mm, +5.6 deg off, the body 4.3 mm from the wall.
    let without = run(false);
    assert!(without.contains("goal:          NOT reached"), "{without}");
    assert!(!without.contains("replans:"), "{without}");
    let with = run(true);
    assert!(
        with.contains("replans:       1 (1 tried; off the path by more than 10.0 mm)"),
        "{with}"
    );
    assert!(
        with.contains("t = 0.0 s at (0.150, 0.030) m, 0.0 deg, +30.0 mm off: new path"),
        "{with}"
    );
    assert!(
        with.contains("goal:          reached the goal line") && with.contains("; within (2 cm"),
        "{with}"
    );
    assert!(with.contains("collision:     none"), "{with}");
}

#[test]
fn replan_needs_path_following_inside_the_envelope() {
    let out = ipmc()
        .args([
            "plan",
            &map_path("narrow-gap.yaml"),
            "--track",
            "--track-mode",
            "seed",
            "--replan",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--replan needs path following"));
    let out = ipmc()
        .args(["plan", &map_path("narrow-gap.yaml"), "--replan"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--replan needs --track"));
    let out = ipmc()
        .args([
            "plan",
            &map_path("narrow-gap.yaml"),
            "--track",
            "--track-start",
            "0.1,x,0",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("--track-start 0.1,x,0: give x_m,y_m,heading_deg"));
}
