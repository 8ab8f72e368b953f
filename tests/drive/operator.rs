//! The operator ends or steers a run: Ctrl-C and SIGTERM stop the vehicle first and finalize
//! the logs (exit 130 and 143), and live commands on stdin change the setpoint within the
//! limits.

use std::io::Write;
use std::process::Stdio;
use std::time::Duration;

use super::harness::*;
use crate::util::{assert_contains, send_signal, temp_dir};

#[test]
fn ctrl_c_stops_the_vehicle_and_finalizes_the_logs() {
    let dir = temp_dir("drive-sigint");
    let emu = Emulator::start(&dir, &["--api", "1"]);
    let scen = scenario(&dir, 2.5, 0.0, 30.0);
    let mut cmd = logged_drive_cmd(&dir, &scen, &emu.pty);
    cmd.args(["--api", "1"]);
    let child = spawn_driving(&mut cmd, &dir);
    let status = send_signal(&child, "INT").expect("kill -INT");
    assert!(status.success());
    let out = child.wait_with_output().expect("drive output");
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert_contains(&stdout(&out), "interrupted (Ctrl-C) (interrupted)");
    assert_contains(&stdout(&out), "stop acknowledged");
    emu.kill();
    check_mcap(&dir.join("drive.mcap"), "interrupted");
    let rows = csv_rows(&dir.join("drive.csv"));
    assert_eq!(events(&rows, "finished")[0]["state"], "interrupted");
}

#[test]
fn sigterm_stops_the_vehicle_like_ctrl_c_and_exits_143() {
    let dir = temp_dir("drive-sigterm");
    let emu = Emulator::start(&dir, &[]);
    let mut cmd = logged_drive_cmd(&dir, &scenario(&dir, 2.5, 0.0, 30.0), &emu.pty);
    let child = spawn_driving(&mut cmd, &dir);
    send_signal(&child, "TERM").expect("kill -TERM");
    let out = child.wait_with_output().expect("drive output");
    assert_eq!(out.status.code(), Some(143), "{}", stderr(&out));
    assert_contains(&stdout(&out), "stop acknowledged");
    emu.kill();
    check_mcap(&dir.join("drive.mcap"), "interrupted");
}

#[test]
fn live_commands_on_stdin_change_the_setpoint_within_the_limits() {
    let dir = temp_dir("drive-stdin");
    let emu = Emulator::start(&dir, &["--api", "transparent"]);
    let scen = scenario(&dir, 2.0, 0.0, 30.0);
    let mut child = spawn_driving(
        drive_on(&dir, &scen, &emu.pty)
            .args(["--api", "transparent", "--out", "drive.csv", "--quiet"])
            .stdin(Stdio::piped()),
        &dir,
    );
    let mut stdin = child.stdin.take().unwrap();
    writeln!(stdin, "a 3.2").unwrap();
    writeln!(stdin, "b 4").unwrap();
    std::thread::sleep(Duration::from_millis(800));
    writeln!(stdin, "quit").unwrap();
    let out = child.wait_with_output().expect("drive output");
    assert!(out.status.success(), "{}", stderr(&out));
    assert_contains(&stdout(&out), "stopped by the operator (operator_stop)");
    assert_contains(&stderr(&out), "bias_v = 4.000 V exceeds the limit 1.000 V");
    emu.kill();
    let rows = csv_rows(&dir.join("drive.csv"));
    let sent: Vec<f64> = events(&rows, "set_drive")
        .iter()
        .map(|r| num(r, "amplitude_v"))
        .collect();
    assert!(
        sent.iter().any(|a| (a - 2.0).abs() < 1e-3) && sent.iter().any(|a| (a - 3.2).abs() < 1e-3),
        "{sent:?}"
    );
    // The rejected bias never went out.
    assert!(events(&rows, "set_drive")
        .iter()
        .all(|r| num(r, "bias_v").abs() < 1e-3));
    let setpoints = events(&rows, "setpoint");
    assert!(setpoints.iter().any(|s| s["detail"] == "operator"));
}
