//! `ipmc drive` against `ipmc emulate`: the emulated vehicle moves as eq 6.2 says for the
//! commanded amplitude, the drive's logs record every command, ack, telemetry and pose, and
//! (ignored by default) the same against the full vehicle model.

use std::io::{BufRead, BufReader};
use std::process::Stdio;

use super::harness::*;
use crate::util::{assert_contains, ipmc, run, temp_dir};

#[test]
fn drive_against_emulate_moves_the_vehicle_at_the_speed_of_the_amplitude() {
    let dir = temp_dir("drive-speed");
    let (emu, pose_port) =
        Emulator::with_poses(&dir, &["--pose-noise", "0.0001", "--out", "vehicle.csv"]);
    let scen = scenario(&dir, 3.5, 0.0, 5.0);
    let out = run(&mut drive_cmd(&dir, &scen, &emu.pty, pose_port), true);
    assert_contains(
        &stdout(&out),
        "the scenario's input schedule completed (completed)",
    );
    assert_contains(&stdout(&out), "stop acknowledged after 1 attempt(s)");
    let emu_out = emu.finish();
    assert_contains(&emu_out, "0 watchdog trips");

    // The drive log: drive commands at 3.5 V, every one acknowledged, telemetry, poses.
    let rows = csv_rows(&dir.join("drive.csv"));
    let drives = events(&rows, "set_drive");
    assert!(drives.len() >= 20, "{} SetDrive in 5 s", drives.len());
    for d in &drives {
        assert!((num(d, "amplitude_v") - 3.5).abs() < 1e-3);
    }
    assert!(events(&rows, "ack").len() >= drives.len());
    let telemetry = events(&rows, "telemetry");
    assert!(telemetry
        .iter()
        .any(|t| t["state"] == "driving" && (num(t, "amplitude_v") - 3.5).abs() < 1e-3));
    assert!((num(telemetry[0], "supply_v") - 6.0).abs() < 1e-9);
    let poses = events(&rows, "pose");
    // A camera at 3 frames/s over about 5 s.
    assert!((12..=20).contains(&poses.len()), "{} poses", poses.len());
    let finished = events(&rows, "finished");
    assert_eq!(finished.len(), 1);
    assert_eq!(finished[0]["state"], "completed");

    // The emulated vehicle follows eq 6.2 for the commanded 3.5 V: v(t) = K A (1 - e^-t/tau),
    // delayed by the demodulator's half period. Compare at the last sample before the stop.
    let table = ipmc_table(&dir.join("vehicle.csv"));
    let driving: Vec<&Vec<f64>> = table.iter().filter(|r| r[9] == 1.0).collect();
    let first = driving.first().expect("the vehicle drove");
    let last = driving.last().unwrap();
    let t_drive = last[0] - first[0];
    assert!((4.5..5.5).contains(&t_drive), "drove {t_drive} s");
    let expect = SPEED_GAIN_MPS_PER_V * 3.5 * (1.0 - (-(t_drive - 0.25) / SPEED_TAU_S).exp());
    let speed = last[4];
    assert!(
        (speed - expect).abs() < 0.05 * expect,
        "speed {:.3} mm/s after {t_drive:.2} s, eq 6.2 expects {:.3} mm/s",
        speed * 1e3,
        expect * 1e3
    );
    // The speed ipmc drive estimated from the tracked poses agrees with the vehicle's.
    let tracked: Vec<f64> = poses
        .iter()
        .filter_map(|p| p["speed_mps"].parse().ok())
        .collect();
    let v_tracked = *tracked.last().expect("a tracked speed");
    assert!(
        (v_tracked - speed).abs() < 0.25 * expect,
        "tracked {v_tracked}, true {speed}"
    );

    let counts = check_mcap(&dir.join("drive.mcap"), "completed");
    for topic in [
        "/drive/command",
        "/drive/ack",
        "/drive/telemetry",
        "/drive/pose",
        "/drive/pose_world",
        "/drive/link_stats",
        "/drive/setpoint",
        "/log",
    ] {
        assert!(
            counts.get(topic).copied().unwrap_or(0) > 0,
            "no {topic} in the MCAP file: {counts:?}"
        );
    }
    assert_eq!(
        counts["/drive/command"],
        drives.len() + events(&rows, "ping").len() + events(&rows, "stop").len()
    );
}

/// The full vehicle model of `ipmc-model` behind the emulator. Ignored by default: it needs a
/// machine that integrates the model in real time (run it with
/// `cargo test -p ipmc-cli --test tests drive_against_the_model -- --ignored`).
#[test]
#[ignore]
fn drive_against_the_model_vehicle() {
    let dir = temp_dir("drive-model");
    let pose_port = free_udp_port();
    let mut child = ipmc()
        .args([
            "emulate",
            "--pty",
            "--physics",
            "model",
            "--duration",
            "10",
            "--out",
            "vehicle.csv",
        ])
        .args(["--pose-udp", &format!("127.0.0.1:{pose_port}")])
        .current_dir(&dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn ipmc emulate");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let first = lines.next().expect("PTY line").expect("PTY line");
    let pty = first.strip_prefix("PTY ").expect("PTY line").to_string();
    let scen = scenario(&dir, 4.0, 0.0, 8.0);
    let mut cmd = drive_cmd(&dir, &scen, &pty, pose_port);
    // The model publishes poses from its own thread; give it slack on a loaded machine.
    cmd.args(["--pose-timeout", "5"]);
    let out = run(&mut cmd, true);
    assert_contains(&stdout(&out), "(completed)");
    let status = child.wait().expect("emulator");
    assert!(status.success());
    let table = ipmc_table(&dir.join("vehicle.csv"));
    let last = table.last().unwrap();
    let moved = (last[1].powi(2) + last[2].powi(2)).sqrt();
    assert!(
        moved > 0.002,
        "the model vehicle moved only {moved} m in 8 s at 4 V"
    );
    // The model kept up with real time: the state log has a row every 50 ms or so.
    let rows_per_s = table.len() as f64 / last[0];
    assert!(rows_per_s > 15.0, "{rows_per_s} rows/s");
    check_mcap(&dir.join("drive.mcap"), "completed");
}
