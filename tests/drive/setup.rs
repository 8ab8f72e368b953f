//! Setting up a run: a missing port, a scenario beyond the limits and a port where no vehicle
//! answers are clear errors (exit 2) before anything is driven; `--help` documents the live
//! commands; a second run ignores what the idle vehicle queued before it.

use std::path::Path;
use std::process::{Output, Stdio};
use std::time::Duration;

use super::harness::*;
use crate::util::{assert_contains, ipmc, run, temp_dir};

/// `ipmc drive SCENARIO --port /dev/ipmc-no-such-radio EXTRA`, which must fail.
fn drive_without_a_radio(scenario: &Path, extra: &[&str]) -> Output {
    run(
        ipmc()
            .arg("drive")
            .arg(scenario)
            .args(["--port", "/dev/ipmc-no-such-radio", "--no-stdin"])
            .args(extra),
        false,
    )
}

#[test]
fn a_missing_port_is_a_clear_error() {
    let dir = temp_dir("drive-noport");
    let scen = scenario(&dir, 3.0, 0.0, 5.0);
    let out = drive_without_a_radio(&scen, &[]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert_contains(
        &err,
        "cannot open serial port /dev/ipmc-no-such-radio at 9600 baud",
    );
    assert_contains(&err, "no such device");
}

#[test]
fn a_scenario_beyond_the_limits_fails_before_the_port_is_opened() {
    let dir = temp_dir("drive-limits");
    let scen = scenario(&dir, 4.5, 0.0, 5.0);
    let out = drive_without_a_radio(&scen, &[]);
    let err = stderr(&out);
    assert_contains(
        &err,
        "input: setpoint rejected: amplitude_v = 4.500 V exceeds the limit 4.000 V",
    );
    assert!(!err.contains("cannot open serial port"), "{err}");
    // The same run is allowed when the operator raises the limit.
    let out = drive_without_a_radio(&scen, &["--max-amplitude", "4.5"]);
    assert_contains(&stderr(&out), "cannot open serial port");
}

#[test]
fn help_documents_the_live_command_syntax() {
    let out = run(ipmc().args(["drive", "--help"]), true);
    let text = stdout(&out);
    for needle in [
        "a 3.0",
        "b -0.5",
        "set 3 0.5 2",
        "resume",
        "stop | quit",
        "udp:127.0.0.1:PORT",
        "csv:FILE",
        "docs/protocol.md",
    ] {
        assert_contains(&text, needle);
    }
    let out = run(ipmc().args(["emulate", "--help"]), true);
    assert_contains(&stdout(&out), "--pty");
    assert_contains(&stdout(&out), "8-bit PWM");
}

#[test]
fn a_port_where_no_vehicle_answers_is_a_setup_error_with_exit_2() {
    let dir = temp_dir("drive-silent-pty");
    use serialport::SerialPort as _;
    let (_master, slave) = serialport::TTYPort::pair().expect("a pseudo-terminal pair");
    let name = slave.name().expect("the pty has a name");
    let out = run(
        drive_on(&dir, &scenario(&dir, 2.0, 0.0, 5.0), &name)
            .args(["--handshake-timeout", "0.5", "--no-stdin", "--quiet"])
            .stdin(Stdio::null()),
        false,
    );
    assert_eq!(out.status.code(), Some(2), "{}", stdout(&out));
    assert_contains(&stdout(&out), "(vehicle_not_responding)");
    let help = stdout(&run(ipmc().args(["drive", "--help"]), true));
    assert_contains(&help, "2 setup error");
    assert_contains(&help, "no vehicle answering");
}

#[test]
fn a_second_run_ignores_what_the_idle_vehicle_sent_before_it() {
    let dir = temp_dir("drive-stale");
    let emu = Emulator::start(&dir, &["--duration", "30"]);
    let mut first = drive_on(&dir, &scenario(&dir, 2.0, 0.0, 3.0), &emu.pty);
    first
        .args(["--out", "first.csv", "--no-stdin", "--quiet"])
        .stdin(Stdio::null());
    run(&mut first, true);
    let first_rows = csv_rows(&dir.join("first.csv"));
    let first_last = max_sent_seq(&first_rows);
    assert!(first_last > 10.0, "{first_last}");
    // The vehicle keeps reporting the first run's last command while nobody listens.
    std::thread::sleep(Duration::from_millis(1500));
    let mut second = logged_drive_cmd(&dir, &scenario(&dir, 2.0, 0.0, 0.6), &emu.pty);
    let out = run(&mut second, true);
    let rows = csv_rows(&dir.join("drive.csv"));
    let sent = max_sent_seq(&rows);
    assert!(
        sent < first_last,
        "the second run is the shorter: {sent} vs {first_last}"
    );
    let telemetry = events(&rows, "telemetry");
    assert!(!telemetry.is_empty(), "this run's telemetry is logged");
    for t in &telemetry {
        let seq = num(t, "seq");
        assert!(
            seq <= sent,
            "telemetry of command #{seq} logged at {} s, but this run sent only up to #{sent}",
            t["t_s"]
        );
    }
    assert_contains(&stdout(&out), "bytes waiting in the port on open discarded");
    // The MCAP types the telemetry's integers as integers.
    let bytes = std::fs::read(dir.join("drive.mcap")).unwrap();
    let mut checked = false;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/drive/telemetry" {
            let text = String::from_utf8_lossy(&m.data).to_string();
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            assert!(v["seq"].is_u64(), "{text}");
            assert!(v["state"].is_u64(), "{text}");
            assert!(v["supply_v"].is_f64(), "{text}");
            let schema = m.channel.schema.as_ref().unwrap();
            let schema: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
            assert_eq!(schema["properties"]["seq"]["type"][0], "integer");
            assert_eq!(schema["properties"]["supply_v"]["type"][0], "number");
            checked = true;
        }
    }
    assert!(checked, "no /drive/telemetry in the MCAP");
    emu.kill();
}
