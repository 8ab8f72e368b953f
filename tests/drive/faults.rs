//! Every injected fault ends in a safe stop with the right reason, a complete CSV log and a
//! finalized MCAP file: corrupted bytes and dropped frames (which must not end the run), a
//! killed emulator (a lost port), a stalled or ended pose stream (the pose timeout), and both
//! at once.

use std::path::Path;
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

use super::harness::*;
use crate::util::{assert_contains, run, temp_dir};

/// Drives a 30 s scenario with `drive_args` against an emulator publishing poses, kills the
/// emulator once the drive is driving, and returns the drive's output and how long it took
/// to end after the kill.
fn drive_until_the_emulator_is_killed(dir: &Path, drive_args: &[&str]) -> (Output, Duration) {
    let (emu, pose_port) = Emulator::with_poses(dir, &[]);
    let scen = scenario(dir, 3.0, 0.0, 30.0);
    let mut cmd = drive_cmd(dir, &scen, &emu.pty, pose_port);
    cmd.args(drive_args);
    let child = spawn_driving(&mut cmd, dir);
    emu.kill();
    let started = Instant::now();
    let out = child.wait_with_output().expect("drive output");
    (out, started.elapsed())
}

#[test]
fn one_percent_corrupted_bytes_and_dropped_frames_still_complete() {
    let dir = temp_dir("drive-faults");
    let (emu, pose_port) = Emulator::with_poses(
        &dir,
        &[
            "--corrupt-rate",
            "0.01",
            "--drop-rate",
            "0.05",
            "--seed",
            "3",
        ],
    );
    let scen = scenario(&dir, 3.0, 0.0, 4.0);
    let out = run(&mut drive_cmd(&dir, &scen, &emu.pty, pose_port), true);
    let text = stdout(&out);
    assert_contains(&text, "(completed)");
    let emu_out = emu.finish();
    assert_contains(&emu_out, "injected:");
    let rows = csv_rows(&dir.join("drive.csv"));
    // The corruption was seen and dropped by the decoders, and did not end the run.
    let stats = events(&rows, "link_stats");
    let last = stats.last().expect("link statistics");
    let field = |name: &str| -> u64 {
        last["detail"]
            .split_whitespace()
            .find_map(|kv| kv.strip_prefix(&format!("{name}=")))
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{name} in {}", last["detail"]))
    };
    assert!(
        field("dropped_bytes") + field("rejected_frames") + field("undecodable") > 0,
        "{}",
        last["detail"]
    );
    assert!(field("missed") > 0, "{}", last["detail"]);
    assert!(field("acks") > 10);
    check_mcap(&dir.join("drive.mcap"), "completed");
}

#[test]
fn killing_the_emulator_ends_in_port_lost_with_complete_logs() {
    let dir = temp_dir("drive-kill");
    let (out, waited) = drive_until_the_emulator_is_killed(
        &dir,
        &["--reconnect-timeout", "1.0", "--pose-timeout", "5"],
    );
    assert!(
        waited < Duration::from_secs(8),
        "drive took {waited:?} to give up"
    );
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}\n{}",
        stdout(&out),
        stderr(&out)
    );
    let text = stdout(&out);
    assert_contains(&text, "serial port lost and not back after");
    assert_contains(&text, "(port_lost)");
    assert_contains(&text, "NOT acknowledged");
    assert_contains(&stderr(&out), "port lost:");
    let rows = csv_rows(&dir.join("drive.csv"));
    assert!(
        !events(&rows, "ack").is_empty(),
        "the run drove before the kill"
    );
    assert_eq!(events(&rows, "finished")[0]["state"], "port_lost");
    check_mcap(&dir.join("drive.mcap"), "port_lost");
}

#[test]
fn a_stalled_pose_stream_ends_in_pose_timeout_and_a_stopped_vehicle() {
    let dir = temp_dir("drive-pose-stall");
    let (emu, pose_port) =
        Emulator::with_poses(&dir, &["--pose-stall-after", "2.0", "--out", "vehicle.csv"]);
    let scen = scenario(&dir, 3.0, 0.5, 30.0);
    let mut cmd = drive_cmd(&dir, &scen, &emu.pty, pose_port);
    cmd.args(["--pose-timeout", "1.0"]);
    let out = run(&mut cmd, false);
    assert_eq!(out.status.code(), Some(1));
    let text = stdout(&out);
    assert_contains(&text, "pose source silent for");
    assert_contains(&text, "(pose_timeout)");
    assert_contains(&text, "stop acknowledged");
    // The emulator's 20 Hz vehicle log must run on past the acknowledged Stop to show it.
    std::thread::sleep(Duration::from_secs(1));
    emu.finish();
    // The vehicle was stopped by the Stop command (state 0), not by its watchdog (state 2).
    let table = ipmc_table(&dir.join("vehicle.csv"));
    let final_state = table.last().unwrap()[9];
    assert_eq!(final_state, 0.0, "vehicle state at the end");
    assert_eq!(table.last().unwrap()[10], 0.0, "no watchdog trip");
    let rows = csv_rows(&dir.join("drive.csv"));
    let last_pose = events(&rows, "pose")
        .last()
        .map(|p| num(p, "t_s"))
        .expect("poses");
    let fin = num(events(&rows, "finished")[0], "t_s");
    assert!(
        (fin - last_pose - 1.0).abs() < 0.3,
        "stopped {:.2} s after the last pose",
        fin - last_pose
    );
    check_mcap(&dir.join("drive.mcap"), "pose_timeout");
}

#[test]
fn the_pose_timeout_ends_a_run_whose_port_and_tracker_went_away_together() {
    let dir = temp_dir("drive-kill-pose");
    let (out, waited) = drive_until_the_emulator_is_killed(
        &dir,
        &["--reconnect-timeout", "20", "--pose-timeout", "1.0"],
    );
    assert!(
        waited < Duration::from_secs(6),
        "drive waited {waited:?}: the pose timeout was not applied while reconnecting"
    );
    assert_eq!(out.status.code(), Some(1));
    assert_contains(&stdout(&out), "(pose_timeout)");
    // Retry warnings on the terminal are sentences; the JSON stays in the logs.
    let err = stderr(&out);
    assert_contains(&err, "reopening the port failed");
    assert!(!err.contains("{\"warning\""), "{err}");
    let rows = csv_rows(&dir.join("drive.csv"));
    assert!(events(&rows, "warning")
        .iter()
        .any(|r| r["detail"].contains("\"warning\":\"reconnect_failed\"")));
    check_mcap(&dir.join("drive.mcap"), "pose_timeout");
}

#[test]
fn a_replayed_pose_file_is_followed_and_its_end_stops_the_vehicle() {
    let dir = temp_dir("drive-replay");
    // Two seconds of a tracker at 3 frames/s, then nothing.
    let mut poses = String::from("# tracker export\nt_s,x_m,y_m,heading_rad\n");
    for k in 0..7 {
        let t = 10.0 + k as f64 / 3.0;
        poses.push_str(&format!("{t},{},0.0,0.0\n", 0.005 * (t - 10.0)));
    }
    std::fs::write(dir.join("poses.csv"), poses).unwrap();
    let emu = Emulator::start(&dir, &[]);
    let scen = scenario(&dir, 3.0, 0.0, 30.0);
    let out = run(
        drive_on(&dir, &scen, &emu.pty)
            .args(["--pose", "csv:poses.csv", "--pose-timeout", "1"])
            .args(["--out", "drive.csv", "--no-stdin", "--quiet"])
            .stdin(Stdio::null()),
        false,
    );
    assert_eq!(out.status.code(), Some(1));
    assert_contains(&stdout(&out), "(pose_timeout)");
    emu.finish();
    let rows = csv_rows(&dir.join("drive.csv"));
    let replayed = events(&rows, "pose");
    assert_eq!(replayed.len(), 7);
    // The replay keeps the file's spacing: 2 s from the first pose to the last.
    let span = num(replayed[6], "t_s") - num(replayed[0], "t_s");
    assert!((span - 2.0).abs() < 0.1, "{span}");
    // 5 mm/s along x, as the file says.
    assert!((num(replayed[6], "speed_mps") - 0.005).abs() < 1e-9);
}
