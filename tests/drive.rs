//! End-to-end tests of `ipmc drive` against `ipmc emulate` over a pseudo-terminal pair: the
//! emulated vehicle moves as eq 6.2 says for the commanded amplitude, and every injected fault
//! ends in a safe stop with the right reason, a complete CSV log and a finalized MCAP file.
//!
//! The emulator runs the seed's linear surrogate physics (`--physics surrogate`), which is
//! deterministic and far faster than real time, so the tests do not depend on the machine's
//! load. Each test takes a few seconds of wall time.

use std::io::{BufRead, BufReader, Write};
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::util::{assert_contains, ipmc, run, temp_dir};

/// Speed gain and time constant of eq 6.2 (the surrogate's plant).
const SPEED_GAIN_MPS_PER_V: f64 = 0.0023827;
const SPEED_TAU_S: f64 = 5.030;

/// A running emulator and the path of its pseudo-terminal.
struct Emulator {
    child: Child,
    pty: String,
    stdout: mpsc::Receiver<String>,
}

impl Emulator {
    fn start(dir: &Path, extra: &[&str]) -> Emulator {
        let mut child = ipmc()
            .args(["emulate", "--pty", "--physics", "surrogate"])
            .args(extra)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn ipmc emulate");
        let stdout = child.stdout.take().expect("emulator stdout");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    return;
                }
            }
        });
        let first = rx
            .recv_timeout(Duration::from_secs(10))
            .expect("the emulator printed no PTY line");
        let pty = first
            .strip_prefix("PTY ")
            .unwrap_or_else(|| panic!("expected `PTY /dev/pts/N`, got `{first}`"))
            .to_string();
        Emulator {
            child,
            pty,
            stdout: rx,
        }
    }

    /// Waits for the emulator to exit by itself (its --duration) and returns its stdout.
    fn finish(mut self) -> String {
        let deadline = Instant::now() + Duration::from_secs(20);
        loop {
            if let Some(status) = self.child.try_wait().expect("wait emulator") {
                let mut err = String::new();
                if let Some(mut e) = self.child.stderr.take() {
                    let _ = std::io::Read::read_to_string(&mut e, &mut err);
                }
                assert!(status.success(), "emulator failed: {status:?}\n{err}");
                break;
            }
            assert!(Instant::now() < deadline, "the emulator did not exit");
            std::thread::sleep(Duration::from_millis(50));
        }
        self.stdout.try_iter().collect::<Vec<_>>().join("\n")
    }

    fn kill(mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A free UDP port on the loopback interface.
fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .map(|a| a.port())
        .expect("a free UDP port")
}

/// A scenario driving a sine of `amplitude_v` for `duration_s`.
fn scenario(dir: &Path, amplitude_v: f64, bias_v: f64, duration_s: f64) -> PathBuf {
    let path = dir.join("drive.yaml");
    std::fs::write(
        &path,
        format!(
            "name: drive test\npreset: autonomous\ninput:\n  kind: sine\n  amplitude_v: {amplitude_v}\n  bias_v: {bias_v}\n  frequency_hz: 2.0\nduration_s: {duration_s}\n"
        ),
    )
    .unwrap();
    path
}

fn drive_cmd(dir: &Path, scenario: &Path, pty: &str, pose_port: u16) -> Command {
    let mut cmd = ipmc();
    cmd.current_dir(dir)
        .args(["drive"])
        .arg(scenario)
        .args([
            "--port",
            pty,
            "--pose",
            &format!("udp:127.0.0.1:{pose_port}"),
        ])
        .args([
            "--out",
            "drive.csv",
            "--mcap",
            "drive.mcap",
            "--no-stdin",
            "--quiet",
        ])
        .stdin(Stdio::null());
    cmd
}

/// The rows of the drive's CSV log (comments skipped), as maps from column to cell.
fn csv_rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    assert_eq!(header[0], "t_s");
    let body = lines.collect::<Vec<_>>().join("\n");
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(body.as_bytes());
    let mut out = Vec::new();
    for rec in reader.records() {
        let rec = rec.expect("csv record");
        out.push(
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(str::to_string))
                .collect(),
        );
    }
    out
}

fn events<'a>(
    rows: &'a [std::collections::HashMap<String, String>],
    name: &str,
) -> Vec<&'a std::collections::HashMap<String, String>> {
    rows.iter().filter(|r| r["event"] == name).collect()
}

fn num(r: &std::collections::HashMap<String, String>, col: &str) -> f64 {
    r[col]
        .parse()
        .unwrap_or_else(|_| panic!("column {col}: `{}`", r[col]))
}

/// Reads the MCAP file back: it must be finished (summary and statistics present), every
/// channel must have a schema, and the `/log` topic must end with the outcome `reason`.
/// Returns the message counts per topic.
fn check_mcap(path: &Path, reason: &str) -> std::collections::HashMap<String, usize> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let summary = mcap::Summary::read(&bytes)
        .expect("readable MCAP")
        .expect("finalized MCAP (summary present)");
    assert!(summary.stats.is_some(), "MCAP statistics missing");
    let mut counts = std::collections::HashMap::new();
    let mut finished = None;
    for m in mcap::MessageStream::new(&bytes).expect("MCAP messages") {
        let m = m.expect("MCAP message");
        assert_eq!(m.log_time, m.publish_time);
        assert!(
            m.channel.schema.is_some(),
            "schemaless channel {}",
            m.channel.topic
        );
        *counts.entry(m.channel.topic.clone()).or_insert(0) += 1;
        if m.channel.topic == "/log" {
            let v: serde_json::Value = serde_json::from_slice(&m.data).expect("log JSON");
            if let Some(text) = v["message"].as_str() {
                if let Some(rest) = text.strip_prefix("run finished: reason=") {
                    finished = Some(rest.split(':').next().unwrap_or("").to_string());
                }
            }
        }
    }
    assert_eq!(
        finished.as_deref(),
        Some(reason),
        "outcome in the MCAP /log"
    );
    assert_eq!(counts.get("/drive/outcome"), Some(&1), "{counts:?}");
    counts
}

/// Waits until the drive's CSV log shows an acknowledged drive command (the log is flushed
/// every second), so that a test acts on a run that is really driving even on a loaded machine.
fn wait_until_driving(dir: &Path) {
    let deadline = Instant::now() + Duration::from_secs(15);
    loop {
        let text = std::fs::read_to_string(dir.join("drive.csv")).unwrap_or_default();
        if text.contains(",set_drive,") && text.contains(",ack,") {
            return;
        }
        assert!(Instant::now() < deadline, "the drive never started driving");
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).to_string()
}

#[test]
fn drive_against_emulate_moves_the_vehicle_at_the_speed_of_the_amplitude() {
    let dir = temp_dir("drive-speed");
    let pose_port = free_udp_port();
    let emu = Emulator::start(
        &dir,
        &[
            "--pose-udp",
            &format!("127.0.0.1:{pose_port}"),
            "--pose-noise",
            "0.0001",
            "--duration",
            "7",
            "--out",
            "vehicle.csv",
        ],
    );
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

/// Reads the emulator's numeric CSV.
fn ipmc_table(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|c| c.trim().parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

#[test]
fn one_percent_corrupted_bytes_and_dropped_frames_still_complete() {
    let dir = temp_dir("drive-faults");
    let pose_port = free_udp_port();
    let emu = Emulator::start(
        &dir,
        &[
            "--pose-udp",
            &format!("127.0.0.1:{pose_port}"),
            "--corrupt-rate",
            "0.01",
            "--drop-rate",
            "0.05",
            "--seed",
            "3",
            "--duration",
            "6",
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
    let pose_port = free_udp_port();
    let emu = Emulator::start(&dir, &["--pose-udp", &format!("127.0.0.1:{pose_port}")]);
    let scen = scenario(&dir, 3.0, 0.0, 30.0);
    let mut cmd = drive_cmd(&dir, &scen, &emu.pty, pose_port);
    cmd.args(["--reconnect-timeout", "1.0", "--pose-timeout", "5"]);
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
    let child = cmd.spawn().expect("spawn drive");
    wait_until_driving(&dir);
    emu.kill();
    let started = Instant::now();
    let out = child.wait_with_output().expect("drive output");
    assert!(
        started.elapsed() < Duration::from_secs(8),
        "drive took {:?} to give up",
        started.elapsed()
    );
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}\n{}",
        stdout(&out),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = stdout(&out);
    assert_contains(&text, "serial port lost and not back after");
    assert_contains(&text, "(port_lost)");
    assert_contains(&text, "NOT acknowledged");
    assert_contains(&String::from_utf8_lossy(&out.stderr), "port lost:");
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
    let pose_port = free_udp_port();
    let emu = Emulator::start(
        &dir,
        &[
            "--pose-udp",
            &format!("127.0.0.1:{pose_port}"),
            "--pose-stall-after",
            "2.0",
            "--duration",
            "5",
            "--out",
            "vehicle.csv",
        ],
    );
    let scen = scenario(&dir, 3.0, 0.5, 30.0);
    let mut cmd = drive_cmd(&dir, &scen, &emu.pty, pose_port);
    cmd.args(["--pose-timeout", "1.0"]);
    let out = run(&mut cmd, false);
    assert_eq!(out.status.code(), Some(1));
    let text = stdout(&out);
    assert_contains(&text, "pose source silent for");
    assert_contains(&text, "(pose_timeout)");
    assert_contains(&text, "stop acknowledged");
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
fn ctrl_c_stops_the_vehicle_and_finalizes_the_logs() {
    let dir = temp_dir("drive-sigint");
    let emu = Emulator::start(&dir, &["--api", "1"]);
    let scen = scenario(&dir, 2.5, 0.0, 30.0);
    let mut cmd = ipmc();
    cmd.current_dir(&dir)
        .arg("drive")
        .arg(&scen)
        .args([
            "--port",
            &emu.pty,
            "--api",
            "1",
            "--out",
            "drive.csv",
            "--mcap",
            "drive.mcap",
            "--no-stdin",
            "--quiet",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let child = cmd.spawn().expect("spawn drive");
    wait_until_driving(&dir);
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill -INT");
    assert!(status.success());
    let out = child.wait_with_output().expect("drive output");
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_contains(&stdout(&out), "interrupted (Ctrl-C) (interrupted)");
    assert_contains(&stdout(&out), "stop acknowledged");
    emu.kill();
    check_mcap(&dir.join("drive.mcap"), "interrupted");
    let rows = csv_rows(&dir.join("drive.csv"));
    assert_eq!(events(&rows, "finished")[0]["state"], "interrupted");
}

#[test]
fn live_commands_on_stdin_change_the_setpoint_within_the_limits() {
    let dir = temp_dir("drive-stdin");
    let emu = Emulator::start(&dir, &["--api", "transparent"]);
    let scen = scenario(&dir, 2.0, 0.0, 30.0);
    let mut child = ipmc()
        .current_dir(&dir)
        .arg("drive")
        .arg(&scen)
        .args([
            "--port",
            &emu.pty,
            "--api",
            "transparent",
            "--out",
            "drive.csv",
            "--quiet",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn drive");
    let mut stdin = child.stdin.take().unwrap();
    wait_until_driving(&dir);
    writeln!(stdin, "a 3.2").unwrap();
    writeln!(stdin, "b 4").unwrap();
    std::thread::sleep(Duration::from_millis(800));
    writeln!(stdin, "quit").unwrap();
    let out = child.wait_with_output().expect("drive output");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_contains(&stdout(&out), "stopped by the operator (operator_stop)");
    assert_contains(
        &String::from_utf8_lossy(&out.stderr),
        "bias_v = 4.000 V exceeds the limit 1.000 V",
    );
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

#[test]
fn a_missing_port_is_a_clear_error() {
    let dir = temp_dir("drive-noport");
    let scen = scenario(&dir, 3.0, 0.0, 5.0);
    let out = run(
        ipmc()
            .arg("drive")
            .arg(&scen)
            .args(["--port", "/dev/ipmc-no-such-radio", "--no-stdin"]),
        false,
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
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
    let out = run(
        ipmc()
            .arg("drive")
            .arg(&scen)
            .args(["--port", "/dev/ipmc-no-such-radio", "--no-stdin"]),
        false,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_contains(
        &err,
        "input: setpoint rejected: amplitude_v = 4.500 V exceeds the limit 4.000 V",
    );
    assert!(!err.contains("cannot open serial port"), "{err}");
    // The same run is allowed when the operator raises the limit.
    let out = run(
        ipmc().arg("drive").arg(&scen).args([
            "--port",
            "/dev/ipmc-no-such-radio",
            "--no-stdin",
            "--max-amplitude",
            "4.5",
        ]),
        false,
    );
    assert_contains(
        &String::from_utf8_lossy(&out.stderr),
        "cannot open serial port",
    );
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
fn a_replayed_pose_file_is_followed_and_its_end_stops_the_vehicle() {
    let dir = temp_dir("drive-replay");
    // Two seconds of a tracker at 3 frames/s, then nothing.
    let mut poses = String::from("# tracker export\nt_s,x_m,y_m,heading_rad\n");
    for k in 0..7 {
        let t = 10.0 + k as f64 / 3.0;
        poses.push_str(&format!("{t},{},0.0,0.0\n", 0.005 * (t - 10.0)));
    }
    std::fs::write(dir.join("poses.csv"), poses).unwrap();
    let emu = Emulator::start(&dir, &["--duration", "6"]);
    let scen = scenario(&dir, 3.0, 0.0, 30.0);
    let out = run(
        ipmc()
            .current_dir(&dir)
            .arg("drive")
            .arg(&scen)
            .args([
                "--port",
                &emu.pty,
                "--pose",
                "csv:poses.csv",
                "--pose-timeout",
                "1",
            ])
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

/// The largest `seq` of the commands this run's CSV says it sent.
fn max_sent_seq(rows: &[std::collections::HashMap<String, String>]) -> f64 {
    rows.iter()
        .filter(|r| ["set_drive", "ping", "stop"].contains(&r["event"].as_str()))
        .filter_map(|r| r["seq"].parse::<f64>().ok())
        .fold(0.0, f64::max)
}

#[test]
fn a_second_run_ignores_what_the_idle_vehicle_sent_before_it() {
    let dir = temp_dir("drive-stale");
    let emu = Emulator::start(&dir, &["--duration", "30"]);
    let mut first = ipmc();
    first
        .current_dir(&dir)
        .arg("drive")
        .arg(scenario(&dir, 2.0, 0.0, 3.0))
        .args([
            "--port",
            &emu.pty,
            "--out",
            "first.csv",
            "--no-stdin",
            "--quiet",
        ])
        .stdin(Stdio::null());
    run(&mut first, true);
    let first_rows = csv_rows(&dir.join("first.csv"));
    let first_last = max_sent_seq(&first_rows);
    assert!(first_last > 10.0, "{first_last}");
    // The vehicle keeps reporting the first run's last command while nobody listens.
    std::thread::sleep(Duration::from_millis(1500));
    let mut second = ipmc();
    second
        .current_dir(&dir)
        .arg("drive")
        .arg(scenario(&dir, 2.0, 0.0, 0.6))
        .args([
            "--port",
            &emu.pty,
            "--out",
            "drive.csv",
            "--mcap",
            "drive.mcap",
        ])
        .args(["--no-stdin", "--quiet"])
        .stdin(Stdio::null());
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

#[test]
fn a_port_where_no_vehicle_answers_is_a_setup_error_with_exit_2() {
    let dir = temp_dir("drive-silent-pty");
    use serialport::SerialPort as _;
    let (_master, slave) = serialport::TTYPort::pair().expect("a pseudo-terminal pair");
    let name = slave.name().expect("the pty has a name");
    let out = run(
        ipmc()
            .current_dir(&dir)
            .arg("drive")
            .arg(scenario(&dir, 2.0, 0.0, 5.0))
            .args([
                "--port",
                &name,
                "--handshake-timeout",
                "0.5",
                "--no-stdin",
                "--quiet",
            ])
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
fn the_pose_timeout_ends_a_run_whose_port_and_tracker_went_away_together() {
    let dir = temp_dir("drive-kill-pose");
    let pose_port = free_udp_port();
    let emu = Emulator::start(&dir, &["--pose-udp", &format!("127.0.0.1:{pose_port}")]);
    let scen = scenario(&dir, 3.0, 0.0, 30.0);
    let mut cmd = drive_cmd(&dir, &scen, &emu.pty, pose_port);
    cmd.args(["--reconnect-timeout", "20", "--pose-timeout", "1.0"]);
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
    let child = cmd.spawn().expect("spawn drive");
    wait_until_driving(&dir);
    emu.kill();
    let started = Instant::now();
    let out = child.wait_with_output().expect("drive output");
    assert!(
        started.elapsed() < Duration::from_secs(6),
        "drive waited {:?}: the pose timeout was not applied while reconnecting",
        started.elapsed()
    );
    assert_eq!(out.status.code(), Some(1));
    assert_contains(&stdout(&out), "(pose_timeout)");
    // Retry warnings on the terminal are sentences; the JSON stays in the logs.
    let err = String::from_utf8_lossy(&out.stderr);
    assert_contains(&err, "reopening the port failed");
    assert!(!err.contains("{\"warning\""), "{err}");
    let rows = csv_rows(&dir.join("drive.csv"));
    assert!(events(&rows, "warning")
        .iter()
        .any(|r| r["detail"].contains("\"warning\":\"reconnect_failed\"")));
    check_mcap(&dir.join("drive.mcap"), "pose_timeout");
}

#[test]
fn sigterm_stops_the_vehicle_like_ctrl_c_and_exits_143() {
    let dir = temp_dir("drive-sigterm");
    let emu = Emulator::start(&dir, &[]);
    let mut cmd = ipmc();
    cmd.current_dir(&dir)
        .arg("drive")
        .arg(scenario(&dir, 2.5, 0.0, 30.0))
        .args([
            "--port",
            &emu.pty,
            "--out",
            "drive.csv",
            "--mcap",
            "drive.mcap",
        ])
        .args(["--no-stdin", "--quiet"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let child = cmd.spawn().expect("spawn drive");
    wait_until_driving(&dir);
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill -TERM");
    let out = child.wait_with_output().expect("drive output");
    assert_eq!(
        out.status.code(),
        Some(143),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_contains(&stdout(&out), "stop acknowledged");
    emu.kill();
    check_mcap(&dir.join("drive.mcap"), "interrupted");
}
