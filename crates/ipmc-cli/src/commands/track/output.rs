//! The outputs of `ipmc track`: the record CSV (header first, shortest round-trip numbers,
//! empty cells for missing frames, the layout `ipmc diagnose --real` reads), the UDP pose
//! stream (`t_s,x_m,y_m,heading_rad`, one datagram per frame, as `ipmc drive --pose udp:`
//! parses it) and the run's summary.

use std::collections::BTreeMap;
use std::io::Write;
use std::net::{SocketAddr, UdpSocket};
use std::path::Path;
use std::time::Duration;

use anyhow::Context;
use ipmc_track::Pose;

/// The CSV header.
pub const HEADER: &str = "t_s,x_m,y_m,heading_rad,confidence";

/// Where poses go.
pub struct Outputs {
    csv: Option<(std::io::BufWriter<std::fs::File>, String)>,
    udp: Option<(UdpSocket, SocketAddr)>,
}

/// `PORT` (loopback) or `ADDR:PORT`.
pub fn parse_udp(s: &str) -> anyhow::Result<SocketAddr> {
    let s = s.strip_prefix("udp:").unwrap_or(s);
    if let Ok(port) = s.parse::<u16>() {
        return Ok(SocketAddr::from(([127, 0, 0, 1], port)));
    }
    s.parse()
        .with_context(|| format!("--udp `{s}`: give PORT or ADDR:PORT (e.g. 127.0.0.1:5005)"))
}

impl Outputs {
    /// Opens the CSV (header written) and the UDP socket.
    pub fn open(csv: Option<&Path>, udp: Option<&str>) -> anyhow::Result<Self> {
        let csv = match csv {
            Some(p) => {
                let f = std::fs::File::create(p)
                    .with_context(|| format!("creating the record {}", p.display()))?;
                let mut w = std::io::BufWriter::new(f);
                writeln!(w, "{HEADER}")?;
                Some((w, p.display().to_string()))
            }
            None => None,
        };
        let udp = match udp {
            Some(s) => {
                let to = parse_udp(s)?;
                let bind: SocketAddr = if to.ip().is_loopback() {
                    "127.0.0.1:0".parse().expect("literal")
                } else if to.is_ipv4() {
                    "0.0.0.0:0".parse().expect("literal")
                } else {
                    "[::]:0".parse().expect("literal")
                };
                let sock = UdpSocket::bind(bind).context("opening the UDP pose socket")?;
                Some((sock, to))
            }
            None => None,
        };
        Ok(Outputs { csv, udp })
    }

    /// One tracked frame.
    pub fn pose(&mut self, t_s: f64, p: &Pose) -> anyhow::Result<()> {
        if let Some((sock, to)) = &self.udp {
            let line = format!("{t_s},{},{},{}\n", p.x_m, p.y_m, p.heading_rad);
            // A receiver that is not (yet) listening must not stop the tracker.
            let _ = sock.send_to(line.as_bytes(), to);
        }
        if let Some((w, name)) = &mut self.csv {
            writeln!(
                w,
                "{t_s},{},{},{},{}",
                p.x_m, p.y_m, p.heading_rad, p.confidence
            )
            .with_context(|| format!("writing {name}"))?;
        }
        Ok(())
    }

    /// One frame without a pose.
    pub fn missing(&mut self, t_s: f64, kind: &str) -> anyhow::Result<()> {
        if let Some((sock, to)) = &self.udp {
            let _ = sock.send_to(format!("# missing {t_s} {kind}\n").as_bytes(), to);
        }
        if let Some((w, name)) = &mut self.csv {
            writeln!(w, "{t_s},,,,0").with_context(|| format!("writing {name}"))?;
        }
        Ok(())
    }

    /// Flushes the CSV.
    pub fn flush(&mut self) -> anyhow::Result<()> {
        if let Some((w, name)) = &mut self.csv {
            w.flush().with_context(|| format!("writing {name}"))?;
        }
        Ok(())
    }

    /// Where the outputs went, for the summary.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some((_, name)) = &self.csv {
            parts.push(name.clone());
        }
        if let Some((_, to)) = &self.udp {
            parts.push(format!("udp {to}"));
        }
        parts.join(", ")
    }
}

/// Counts and messages of a run.
#[derive(Default)]
pub struct Summary {
    tracked: usize,
    missing: BTreeMap<String, usize>,
    last_kind: Option<String>,
    confidence_sum: f64,
    latencies: Vec<Duration>,
}

impl Summary {
    /// A tracked frame and its latency from arrival to sent.
    pub fn tracked(&mut self, p: &Pose, latency: Duration) {
        self.tracked += 1;
        self.confidence_sum += p.confidence;
        self.latencies.push(latency);
        self.last_kind = None;
    }

    /// A missing frame: the message is printed for the first frame of a run of one reason.
    pub fn missing(&mut self, name: &str, t_s: f64, kind: &str, reason: &str, quiet: bool) {
        *self.missing.entry(kind.to_string()).or_default() += 1;
        if !quiet && self.last_kind.as_deref() != Some(kind) {
            eprintln!("frame {name} (t = {t_s} s): missing: {reason}");
        }
        self.last_kind = Some(kind.to_string());
    }

    /// Prints the summary.
    pub fn print(&mut self, frames: usize, busy: Duration, outputs: String) {
        let missing: usize = self.missing.values().sum();
        println!(
            "ipmc track: {frames} frames, {} tracked, {missing} missing{}",
            self.tracked,
            if outputs.is_empty() {
                String::new()
            } else {
                format!(" -> {outputs}")
            }
        );
        if missing > 0 {
            let parts: Vec<String> = self
                .missing
                .iter()
                .map(|(k, n)| format!("{k} {n}"))
                .collect();
            println!("  missing   {}", parts.join(", "));
        }
        if self.tracked > 0 {
            println!(
                "  confidence mean {:.3}",
                self.confidence_sum / self.tracked as f64
            );
        }
        if frames > 0 {
            println!(
                "  speed     {:.0} frames/s of processing (decode excluded), {:.2} ms per frame",
                frames as f64 / busy.as_secs_f64().max(1e-9),
                1e3 * busy.as_secs_f64() / frames as f64
            );
        }
        if !self.latencies.is_empty() {
            self.latencies.sort();
            let med = self.latencies[self.latencies.len() / 2];
            let max = *self.latencies.last().expect("non-empty");
            println!(
                "  latency   frame in hand -> pose sent: median {:.2} ms, max {:.2} ms",
                med.as_secs_f64() * 1e3,
                max.as_secs_f64() * 1e3
            );
        }
    }
}
