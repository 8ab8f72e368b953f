//! Pose input of `ipmc drive`: the vehicle's position and heading from an external tracker.
//!
//! The seed tracks two LEDs on the vehicle with a camera (3 frames/s in ch 4.6, a Basler camera
//! in the ch 6.4 set-up) and computes position and heading on the PC. `ipmc drive` takes those
//! poses from a UDP socket (one line or datagram per frame), from standard input, or replays
//! them from a CSV file. A pose line is four numbers, comma or whitespace separated:
//!
//! ```text
//! t_s, x_m, y_m, heading_rad       # tracker time, position in the tank frame, heading
//! ```
//!
//! The speed `v_h` of eq 5.1 is estimated from the positions over a sliding window.

use std::collections::VecDeque;
use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::str::FromStr;
use std::sync::mpsc::{self, Receiver};
use std::time::Duration;

use anyhow::{anyhow, Context};

/// One tracker frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSample {
    /// The tracker's own time stamp, s.
    pub tracker_t_s: f64,
    /// Position in the tank frame, m.
    pub x_m: f64,
    /// Position in the tank frame, m.
    pub y_m: f64,
    /// Heading (yaw) angle, rad.
    pub heading_rad: f64,
}

/// Parses `t, x, y, heading`; the error says what is wrong with the line.
pub fn parse_pose_line(line: &str) -> Result<PoseSample, String> {
    let fields: Vec<&str> = line
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .collect();
    if fields.len() != 4 {
        return Err(format!(
            "expected 4 numbers `t_s, x_m, y_m, heading_rad`, found {} fields in `{}`",
            fields.len(),
            line.trim()
        ));
    }
    let mut v = [0.0; 4];
    for (k, (f, name)) in fields
        .iter()
        .zip(["t_s", "x_m", "y_m", "heading_rad"])
        .enumerate()
    {
        v[k] = f
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                format!(
                    "`{f}` is not a finite number for {name} in `{}`",
                    line.trim()
                )
            })?;
    }
    Ok(PoseSample {
        tracker_t_s: v[0],
        x_m: v[1],
        y_m: v[2],
        heading_rad: v[3],
    })
}

/// Whether a line looks like a pose (starts with a number) rather than an operator command.
pub fn looks_like_pose(line: &str) -> bool {
    line.trim_start()
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_digit() || c == '-' || c == '+' || c == '.')
}

/// Where poses come from (`--pose`).
#[derive(Debug, Clone, PartialEq)]
pub enum PoseSpec {
    /// `udp:ADDR:PORT` or `udp:PORT` (loopback).
    Udp(SocketAddr),
    /// `stdin`: numeric lines of standard input.
    Stdin,
    /// `csv:FILE`: replay columns `t_s, x_m, y_m, heading_rad` in real time.
    Csv(PathBuf),
}

impl FromStr for PoseSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let hint = "use udp:127.0.0.1:PORT, udp:PORT, stdin or csv:FILE";
        if s == "stdin" || s == "-" {
            return Ok(PoseSpec::Stdin);
        }
        if let Some(rest) = s.strip_prefix("csv:") {
            if rest.is_empty() {
                return Err(format!("`{s}`: missing file name; {hint}"));
            }
            return Ok(PoseSpec::Csv(PathBuf::from(rest)));
        }
        if let Some(rest) = s.strip_prefix("udp:") {
            if let Ok(port) = rest.parse::<u16>() {
                return Ok(PoseSpec::Udp(SocketAddr::from(([127, 0, 0, 1], port))));
            }
            return rest
                .parse::<SocketAddr>()
                .map(PoseSpec::Udp)
                .map_err(|e| format!("`{s}`: {e}; {hint}"));
        }
        Err(format!("unknown pose source `{s}`; {hint}"))
    }
}

/// A message from a pose thread.
#[derive(Debug, Clone)]
pub enum PoseMsg {
    /// A parsed pose.
    Pose(PoseSample),
    /// A line that could not be parsed.
    Bad(String),
    /// Nothing arrived for a while (lets the thread notice that the main loop has ended).
    Idle,
}

/// Binds `addr` and forwards every pose line of every datagram. The thread ends when the
/// receiver is dropped.
pub fn spawn_udp(addr: SocketAddr) -> anyhow::Result<Receiver<PoseMsg>> {
    let socket = UdpSocket::bind(addr).with_context(|| {
        format!("cannot bind the pose socket {addr} (is another program using the port? pick another with --pose udp:127.0.0.1:PORT)")
    })?;
    socket
        .set_read_timeout(Some(Duration::from_millis(100)))
        .context("setting the pose socket timeout")?;
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("pose-udp".into())
        .spawn(move || {
            let mut buf = [0u8; 2048];
            loop {
                match socket.recv_from(&mut buf) {
                    Ok((n, _)) => {
                        let text = String::from_utf8_lossy(&buf[..n]);
                        for line in text
                            .lines()
                            .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
                        {
                            let msg = match parse_pose_line(line) {
                                Ok(p) => PoseMsg::Pose(p),
                                Err(e) => PoseMsg::Bad(e),
                            };
                            if tx.send(msg).is_err() {
                                return;
                            }
                        }
                    }
                    Err(e)
                        if matches!(
                            e.kind(),
                            std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                        ) =>
                    {
                        // Nothing this time; check that the main loop still listens.
                        if tx.send(PoseMsg::Idle).is_err() {
                            return;
                        }
                    }
                    Err(e) => {
                        let _ = tx.send(PoseMsg::Bad(format!("pose socket: {e}")));
                        return;
                    }
                }
            }
        })
        .context("starting the pose thread")?;
    Ok(rx)
}

/// Poses of a CSV file, replayed in real time from the start of the drive.
#[derive(Debug)]
pub struct Replay {
    rows: VecDeque<PoseSample>,
    t0: f64,
}

impl Replay {
    /// Reads `t_s, x_m, y_m, heading_rad` from `path` (other columns are ignored).
    pub fn load(path: &std::path::Path) -> anyhow::Result<Self> {
        let table = crate::table::read_table(path)?;
        table.require(&["t_s", "x_m", "y_m", "heading_rad"])?;
        let t = table.time_column("t_s", 1)?;
        let x = table.complete_column("x_m")?;
        let y = table.complete_column("y_m")?;
        let h = table.complete_column("heading_rad")?;
        let rows: VecDeque<PoseSample> = (0..t.len())
            .map(|k| PoseSample {
                tracker_t_s: t[k],
                x_m: x[k],
                y_m: y[k],
                heading_rad: h[k],
            })
            .collect();
        let t0 = rows
            .front()
            .map(|p| p.tracker_t_s)
            .ok_or_else(|| anyhow!("{}: no pose rows", path.display()))?;
        Ok(Replay { rows, t0 })
    }

    /// Poses due by `elapsed_s` seconds into the replay.
    pub fn due(&mut self, elapsed_s: f64) -> Vec<PoseSample> {
        let mut out = Vec::new();
        while let Some(p) = self.rows.front() {
            if p.tracker_t_s - self.t0 > elapsed_s {
                break;
            }
            out.extend(self.rows.pop_front());
        }
        out
    }
}

/// Speed `v_h = sqrt(x'^2 + y'^2)` (eq 5.1) from the positions of the last `window_s` seconds
/// of tracker time. Over a window of several frames the LED-tracking noise averages out; the
/// estimate lags by half the window.
#[derive(Debug, Clone)]
pub struct SpeedEstimator {
    window_s: f64,
    samples: VecDeque<PoseSample>,
}

impl SpeedEstimator {
    /// An estimator over `window_s` seconds.
    pub fn new(window_s: f64) -> Self {
        SpeedEstimator {
            window_s,
            samples: VecDeque::new(),
        }
    }

    /// Adds a pose (out-of-order or repeated time stamps restart the window).
    pub fn push(&mut self, p: PoseSample) {
        if self
            .samples
            .back()
            .is_some_and(|b| p.tracker_t_s <= b.tracker_t_s)
        {
            self.samples.clear();
        }
        self.samples.push_back(p);
        while self
            .samples
            .front()
            .is_some_and(|f| p.tracker_t_s - f.tracker_t_s > self.window_s)
            && self.samples.len() > 2
        {
            self.samples.pop_front();
        }
    }

    /// The speed estimate, m/s, once two poses are known.
    pub fn speed_mps(&self) -> Option<f64> {
        let (a, b) = (self.samples.front()?, self.samples.back()?);
        let dt = b.tracker_t_s - a.tracker_t_s;
        (dt > 0.0).then(|| ((b.x_m - a.x_m).powi(2) + (b.y_m - a.y_m).powi(2)).sqrt() / dt)
    }

    /// The latest pose.
    pub fn last(&self) -> Option<&PoseSample> {
        self.samples.back()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_pose_lines() {
        let p = parse_pose_line("1.5, 0.01,-0.02 0.3").unwrap();
        assert_eq!(p.tracker_t_s, 1.5);
        assert_eq!(p.y_m, -0.02);
        assert!(parse_pose_line("1, 2, 3")
            .unwrap_err()
            .contains("found 3 fields"));
        assert!(parse_pose_line("1, 2, x, 4")
            .unwrap_err()
            .contains("`x` is not a finite number for y_m"));
        assert!(parse_pose_line("1, 2, NaN, 4").is_err());
        assert!(looks_like_pose(" -0.5, 1, 2, 3"));
        assert!(!looks_like_pose("a 3.0"));
    }

    #[test]
    fn pose_specs() {
        assert_eq!(
            "udp:5005".parse::<PoseSpec>().unwrap(),
            PoseSpec::Udp("127.0.0.1:5005".parse().unwrap())
        );
        assert_eq!(
            "udp:127.0.0.1:6000".parse::<PoseSpec>().unwrap(),
            PoseSpec::Udp("127.0.0.1:6000".parse().unwrap())
        );
        assert_eq!("stdin".parse::<PoseSpec>().unwrap(), PoseSpec::Stdin);
        assert_eq!(
            "csv:a.csv".parse::<PoseSpec>().unwrap(),
            PoseSpec::Csv("a.csv".into())
        );
        assert!("tcp:1"
            .parse::<PoseSpec>()
            .unwrap_err()
            .contains("udp:127.0.0.1:PORT"));
    }

    #[test]
    fn speed_of_a_straight_run_at_3_frames_per_second() {
        // 8 mm/s along a 30 degree line, sampled like the seed's camera.
        let mut s = SpeedEstimator::new(1.0);
        for k in 0..10 {
            let t = k as f64 / 3.0;
            let d = 0.008 * t;
            s.push(PoseSample {
                tracker_t_s: t,
                x_m: d * (30f64.to_radians()).cos(),
                y_m: d * (30f64.to_radians()).sin(),
                heading_rad: 30f64.to_radians(),
            });
        }
        assert!((s.speed_mps().unwrap() - 0.008).abs() < 1e-12);
    }
}
