//! The harness of the `ipmc drive` end-to-end tests: an `ipmc emulate` on a pseudo-terminal,
//! the drive command lines, and readers of the drive's CSV log, its MCAP file and the
//! emulator's vehicle log.

use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::util::{ipmc, send_signal};

/// Speed gain of eq 6.2 (the surrogate's plant), m/s per V.
pub const SPEED_GAIN_MPS_PER_V: f64 = 0.0023827;
/// Time constant of eq 6.2, s.
pub const SPEED_TAU_S: f64 = 5.030;

/// A row of the drive's CSV log: column name to cell.
pub type Row = HashMap<String, String>;

/// A running emulator and the path of its pseudo-terminal.
pub struct Emulator {
    child: Child,
    pub pty: String,
    stdout: mpsc::Receiver<String>,
}

impl Emulator {
    /// Starts `ipmc emulate --pty --physics surrogate` with `extra` flags in `dir` and waits
    /// for the line naming its pseudo-terminal.
    pub fn start(dir: &Path, extra: &[&str]) -> Emulator {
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

    /// An emulator that also publishes its poses over UDP, and the port it sends them to.
    pub fn with_poses(dir: &Path, extra: &[&str]) -> (Emulator, u16) {
        let pose_port = free_udp_port();
        let pose_udp = format!("127.0.0.1:{pose_port}");
        let mut args = vec!["--pose-udp", pose_udp.as_str()];
        args.extend_from_slice(extra);
        (Emulator::start(dir, &args), pose_port)
    }

    /// Stops the emulator as a terminal's `kill` would (SIGTERM: it finishes its logs and
    /// prints its summary) and returns its stdout. The tests stop it once `drive` is done
    /// rather than giving it a `--duration`: on a loaded machine a fixed lifetime can end
    /// before a late-starting drive does, which reads as a lost port.
    pub fn finish(mut self) -> String {
        let _ = send_signal(&self.child, "TERM");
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

    /// Kills the emulator at once, as a pulled cable would.
    pub fn kill(self) {
        drop(self);
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A free UDP port on the loopback interface.
pub fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .map(|a| a.port())
        .expect("a free UDP port")
}

/// A scenario driving a sine of `amplitude_v` for `duration_s`.
pub fn scenario(dir: &Path, amplitude_v: f64, bias_v: f64, duration_s: f64) -> PathBuf {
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

/// `ipmc drive SCENARIO --port PTY`, run in `dir`.
pub fn drive_on(dir: &Path, scenario: &Path, pty: &str) -> Command {
    let mut cmd = ipmc();
    cmd.current_dir(dir)
        .arg("drive")
        .arg(scenario)
        .args(["--port", pty]);
    cmd
}

/// [`drive_on`] logging to `drive.csv` and `drive.mcap`, without the stdin console, quiet.
pub fn logged_drive_cmd(dir: &Path, scenario: &Path, pty: &str) -> Command {
    let mut cmd = drive_on(dir, scenario, pty);
    cmd.args([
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

/// [`logged_drive_cmd`] following the emulator's poses on UDP `pose_port`.
pub fn drive_cmd(dir: &Path, scenario: &Path, pty: &str, pose_port: u16) -> Command {
    let mut cmd = logged_drive_cmd(dir, scenario, pty);
    cmd.args(["--pose", &format!("udp:127.0.0.1:{pose_port}")]);
    cmd
}

/// Spawns `cmd` with its output captured and returns once its log shows it driving.
pub fn spawn_driving(cmd: &mut Command, dir: &Path) -> Child {
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
    let child = cmd.spawn().expect("spawn drive");
    wait_until_driving(dir);
    child
}

/// The rows of the drive's CSV log (comments skipped), as maps from column to cell.
pub fn csv_rows(path: &Path) -> Vec<Row> {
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

/// The rows of one event kind (`set_drive`, `ack`, `pose`, ...).
pub fn events<'a>(rows: &'a [Row], name: &str) -> Vec<&'a Row> {
    rows.iter().filter(|r| r["event"] == name).collect()
}

/// A numeric cell of a row.
pub fn num(r: &Row, col: &str) -> f64 {
    r[col]
        .parse()
        .unwrap_or_else(|_| panic!("column {col}: `{}`", r[col]))
}

/// Reads the MCAP file back: it must be finished (summary and statistics present), every
/// channel must have a schema, and the `/log` topic must end with the outcome `reason`.
/// Returns the message counts per topic.
pub fn check_mcap(path: &Path, reason: &str) -> HashMap<String, usize> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let summary = mcap::Summary::read(&bytes)
        .expect("readable MCAP")
        .expect("finalized MCAP (summary present)");
    assert!(summary.stats.is_some(), "MCAP statistics missing");
    let mut counts = HashMap::new();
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

/// The standard output of a finished command, as text.
pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// The standard error of a finished command, as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}

/// Reads the emulator's numeric CSV.
pub fn ipmc_table(path: &Path) -> Vec<Vec<f64>> {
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

/// The largest `seq` of the commands this run's CSV says it sent.
pub fn max_sent_seq(rows: &[Row]) -> f64 {
    rows.iter()
        .filter(|r| ["set_drive", "ping", "stop"].contains(&r["event"].as_str()))
        .filter_map(|r| r["seq"].parse::<f64>().ok())
        .fold(0.0, f64::max)
}
