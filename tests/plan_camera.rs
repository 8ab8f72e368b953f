//! Issue 13, item 5: `ipmc plan --track --track-camera camera:...` closes the loop on the
//! overhead camera's frames (3 fps, noise, latency) instead of the true pose, and the
//! report says how far the vehicle got and why. Measured on the narrow-gap map with the
//! embedded tethered vehicle: with the ch 7 PI gains (K_phi = 50 V/rad, tuned on the
//! 20 Hz true heading) the camera's 0.33 s latency plus the 1 s frame mean puts the
//! heading loop into a limit cycle (0.40 m short of the goal; fin damping off, K_u x
//! 0.0567, the hold rule's path); with K_phi = 12 V/rad (one trial, on this map) it
//! reaches the goal (3.2 mm, +1.3 deg), though the body grazes the wall below the gap.
//! Neither is a validation: they show what the camera changes.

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
fn camera_in_the_loop_reports_how_far_it_got_and_why() {
    let stiff = plan_with_camera(None);
    assert!(
        stiff.contains("camera:        3 fps, 0.33 s latency: "),
        "{stiff}"
    );
    // Either reached, or how far along the path it got and the reason.
    let goal = stiff
        .lines()
        .find(|l| l.starts_with("goal:"))
        .unwrap_or_else(|| panic!("no goal line:\n{stiff}"));
    assert!(
        goal.contains("reached the goal line")
            || (goal.contains("NOT reached: got ") && goal.contains(" m along the path")),
        "{goal}"
    );

    let dir = temp_dir("plan-camera");
    let soft = dir.join("soft-heading.yaml");
    std::fs::write(
        &soft,
        "name: tethered, heading gain 12 V/rad\npreset: tethered\ncontroller:\n  kind: pi\n  heading_gain_v_per_rad: 12\n  heading_integral_gain_v_per_rad_s: 2.4\n",
    )
    .unwrap();
    let out = plan_with_camera(Some(&soft));
    // Measured: 3.2 mm and +1.3 deg from the goal at t = 297 s.
    assert!(
        out.contains("goal:          reached the goal line") && out.contains("; within (2 cm"),
        "{out}"
    );
}
