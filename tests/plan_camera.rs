//! Issue 13, item 5: `ipmc plan --track --track-camera camera:...` closes the loop on the
//! overhead camera's frames (3 fps, noise, latency) instead of the true pose, and the
//! report says how far the vehicle got and why. With the ch 7 PI gains (K_phi = 50 V/rad,
//! tuned on the 20 Hz true heading) the camera's 0.33 s latency plus the 1 s frame mean
//! puts the heading loop into a limit cycle; the camera loop's default heading gains
//! (6 V/rad, 1.2 V/(rad s), chosen on the tuning maps: docs/planning-evidence.md) reach
//! the goal on the narrow-gap map (run in the same sweep as the tuning maps, so this is a
//! regression test, not a validation; the held-out maps are in the evidence document).

use crate::util::{ipmc, repo_root, run, temp_dir};

fn plan_with_camera(scenario: Option<&std::path::Path>) -> String {
    let mut cmd = ipmc();
    cmd.arg("plan")
        .arg(repo_root().join("scenarios/maps/narrow-gap.yaml"))
        .arg("--track");
    if let Some(s) = scenario {
        cmd.arg(s);
    }
    cmd.args(["--track-camera", "camera:fps=3,noise_mm=0.5,seed=7"]);
    let out = run(&mut cmd, true);
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn camera_loop_defaults_reach_the_goal_where_the_ch7_gains_limit_cycle() {
    let soft = plan_with_camera(None);
    assert!(
        soft.contains("camera:        3 fps, 0.33 s latency: ")
            && soft.contains("; the camera loop's heading gains 6 V/rad, 1.2 V/(rad s)"),
        "{soft}"
    );
    // Measured (18:45 UTC): reached at t = 317.9 s within 2 cm and 10 deg, the body 2.6 mm
    // clear of the original obstacles.
    assert!(
        soft.contains("goal:          reached the goal line") && soft.contains("; within (2 cm"),
        "{soft}"
    );
    assert!(soft.contains("collision:     none"), "{soft}");

    // A scenario's own controller is used as given: the ch 7 gains behind the camera.
    let dir = temp_dir("plan-camera");
    let stiff = dir.join("ch7-gains.yaml");
    std::fs::write(
        &stiff,
        "name: tethered, the ch 7 PI gains\npreset: tethered\ncontroller:\n  kind: pi\n  heading_gain_v_per_rad: 50\n  heading_integral_gain_v_per_rad_s: 10\n",
    )
    .unwrap();
    let out = plan_with_camera(Some(&stiff));
    assert!(!out.contains("the camera loop's heading gains"), "{out}");
    // Either reached, or how far along the path it got and the reason (measured: 0.514 of
    // 0.917 m along by t = 390 s).
    let goal = out
        .lines()
        .find(|l| l.starts_with("goal:"))
        .unwrap_or_else(|| panic!("no goal line:\n{out}"));
    assert!(
        goal.contains("NOT reached: got ") && goal.contains(" m along the path"),
        "{goal}"
    );
}
