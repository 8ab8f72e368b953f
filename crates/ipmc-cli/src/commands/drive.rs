//! `ipmc drive`: drive a real vehicle over an XBee radio link (seed ch 4.5.2, 6.4).
//!
//! The scenario's `input:` (a sine, a bias step or a schedule) is sent to the vehicle as drive
//! commands of the vehicle protocol (docs/protocol.md); setpoints can be changed live on
//! standard input. Poses from an external tracker (UDP, standard input or a CSV replay) are
//! logged and watched: a tracker that goes silent stops the vehicle. The safety logic is
//! `ipmc_link::Supervisor` (limits before sending, Stop retried on every way out, reconnect with
//! backoff while the vehicle is held stopped); this module only wires it to the terminal, the
//! pose sources and the logs.
//!
//! The seam for closed-loop control is [`source::SetpointSource`]: the scenario's open-loop
//! input is one implementation, [`source::ClosedLoop`] runs an `ipmc-control` controller on the
//! tracked pose. Once scenarios name a controller, `drive` builds it here exactly as
//! `ipmc simulate` does.

mod log;
mod operator;
mod pose;
mod source;

use std::io::{BufRead, IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};

use anyhow::{anyhow, Context};
use ipmc_link::transport::{SerialConfig, SerialConnector, SerialTransport};
use ipmc_link::xbee::{Frame, BROADCAST_64, UNKNOWN_16};
use ipmc_link::{
    Clock, DriveLimits, LinkConfig, LinkMode, Message, MonotonicClock, PhaseName, RadioFamily,
    Session, SessionEvent, Setpoint, StopReason, SupervisorConfig,
};

use self::log::{DriveLog, Row};
use self::operator::{parse_operator_line, OperatorCommand};
use self::pose::{
    looks_like_pose, parse_pose_line, PoseMsg, PoseSample, PoseSpec, Replay, SpeedEstimator,
};
use self::source::{OpenLoop, PoseEstimate, SetpointSource};
use crate::mcap_log::{LogLevel as Level, Scalar};

const AFTER_HELP: &str = "\
Examples:
  ipmc emulate --pty --pose-udp 127.0.0.1:5005          # in one terminal: prints PTY /dev/pts/N
  ipmc drive scenarios/vehicle-4v.yaml --port /dev/pts/N --pose udp:5005 --mcap run.mcap
  ipmc drive scenarios/heading-bias.yaml --port /dev/ttyUSB0 --api 2 --dest 0013A20041510C0E
  ipmc drive scenarios/vehicle-4v.yaml --port /dev/ttyUSB0 --pose csv:tracker.csv --out run.csv

Live commands on standard input (one per line):
  a 3.0          set the amplitude, V         b -0.5        set the bias, V
  f 2            set the frequency, Hz        set 3 0.5 2   amplitude, bias and frequency
  zero           0 V, keep the link alive     resume        back to the scenario's input
  stop | quit    stop the vehicle and end the run (exit 0)
With --pose stdin, lines starting with a number are poses `t_s, x_m, y_m, heading_rad`.

Pose sources: udp:127.0.0.1:PORT (or udp:PORT, loopback) takes one pose per line or datagram,
`t_s, x_m, y_m, heading_rad`; stdin; csv:FILE replays columns t_s, x_m, y_m, heading_rad.

Safety: every setpoint is checked against --max-amplitude/--max-bias/--max-peak before it is
sent. Ctrl-C, the end of the scenario, `stop`, a silent pose source (--pose-timeout), missing
acks (--ack-silence) or a vehicle fault send Stop until it is acknowledged, then exit with the
reason. A lost port is reopened with backoff (--reconnect-timeout) while the vehicle's 1 s
watchdog holds it at 0 V. Exit status: 0 completed or stopped by the operator, 1 safety stop
while driving, 2 setup error (bad options or scenario, missing port, no vehicle answering the
handshake), 130 Ctrl-C, 143 SIGTERM. The protocol is documented in docs/protocol.md.";

/// Options of `ipmc drive`.
#[derive(Debug, clap::Args)]
#[command(after_help = AFTER_HELP)]
pub struct Args {
    /// Scenario file: its `input:` (sine, step or schedule) and `duration_s` are driven.
    pub scenario: PathBuf,
    /// Serial port of the PC's XBee (e.g. /dev/ttyUSB0, or the path `ipmc emulate --pty` prints).
    #[arg(long)]
    pub port: String,
    /// Baud rate of the serial port (the radio's BD setting).
    #[arg(long, default_value_t = 9600)]
    pub baud: u32,
    /// The radio's API mode: 1, 2 (escaped) or transparent.
    #[arg(long, default_value = "2", value_parser = parse_api)]
    pub api: LinkMode,
    /// Radio family: zigbee (also DigiMesh; frames 0x10/0x90) or 802.15.4 (0x00/0x80).
    #[arg(long, default_value = "zigbee", value_parser = parse_radio)]
    pub radio: RadioFamily,
    /// 64-bit address of the vehicle's radio (SH+SL, 16 hex digits); default broadcast.
    #[arg(long, value_parser = parse_hex_u64)]
    pub dest: Option<u64>,
    /// 16-bit address of the vehicle's radio (hex); on 802.15.4 selects 16-bit TX frames.
    #[arg(long, value_parser = parse_hex_u16)]
    pub dest16: Option<u16>,
    /// Pose source: udp:127.0.0.1:PORT, udp:PORT, stdin or csv:FILE.
    #[arg(long)]
    pub pose: Option<PoseSpec>,
    /// Stop when the pose source is silent this long, s (only with --pose).
    #[arg(long, default_value_t = 1.5)]
    pub pose_timeout: f64,
    /// Write an MCAP log (JSON channels, for Foxglove or PlotJuggler).
    #[arg(long)]
    pub mcap: Option<PathBuf>,
    /// Write a CSV event log.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Drive for this long instead of the scenario's duration_s, s.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Override a scenario field, e.g. --set input.amplitude_v=3 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Largest amplitude ever sent, V (seed ch 6.3: 4 V).
    #[arg(long, default_value_t = 4.0)]
    pub max_amplitude: f64,
    /// Largest bias magnitude ever sent, V.
    #[arg(long, default_value_t = 1.0)]
    pub max_bias: f64,
    /// Largest |bias| + amplitude ever sent, V (at most 5, the IPMC limit).
    #[arg(long, default_value_t = 5.0)]
    pub max_peak: f64,
    /// Period of setpoint resends, s (the vehicle's watchdog is 1 s).
    #[arg(long, default_value_t = 0.2)]
    pub keepalive: f64,
    /// Stop when no ack arrived for this long, s.
    #[arg(long, default_value_t = 2.0)]
    pub ack_silence: f64,
    /// The vehicle must answer the first ping within this long, s.
    #[arg(long, default_value_t = 3.0)]
    pub handshake_timeout: f64,
    /// Keep trying to reopen a lost port this long, s (0: end the run at once).
    #[arg(long, default_value_t = 30.0)]
    pub reconnect_timeout: f64,
    /// Do not read live commands from standard input.
    #[arg(long)]
    pub no_stdin: bool,
    /// No status line.
    #[arg(long)]
    pub quiet: bool,
}

fn parse_api(s: &str) -> Result<LinkMode, String> {
    LinkMode::parse_cli(s)
        .ok_or_else(|| format!("`{s}`: use 1, 2 or transparent (the radio's AP setting)"))
}

fn parse_radio(s: &str) -> Result<RadioFamily, String> {
    RadioFamily::parse_cli(s).ok_or_else(|| format!("`{s}`: use zigbee, digimesh or 802.15.4"))
}

fn parse_hex_u64(s: &str) -> Result<u64, String> {
    let t = s.trim_start_matches("0x").replace([' ', ':'], "");
    u64::from_str_radix(&t, 16)
        .map_err(|e| format!("`{s}`: {e}; give 16 hex digits, SH then SL, e.g. 0013A20041510C0E"))
}

fn parse_hex_u16(s: &str) -> Result<u16, String> {
    u16::from_str_radix(s.trim_start_matches("0x"), 16)
        .map_err(|e| format!("`{s}`: {e}; give 4 hex digits"))
}

/// Reads standard input line by line into a channel.
fn spawn_stdin() -> Receiver<String> {
    let (tx, rx) = mpsc::channel();
    let _ = std::thread::Builder::new()
        .name("stdin".into())
        .spawn(move || {
            let stdin = std::io::stdin();
            for line in stdin.lock().lines() {
                match line {
                    Ok(l) => {
                        if tx.send(l).is_err() {
                            return;
                        }
                    }
                    Err(_) => return,
                }
            }
        });
    rx
}

/// The exit status for an outcome.
/// The exit status `--help` documents: 0 completed or stopped by the operator, 1 a safety
/// stop while driving, 2 a setup error (no vehicle answered the handshake), 130/143 a
/// stop by Ctrl-C/SIGTERM.
fn exit_code(reason: &StopReason) -> ExitCode {
    match reason {
        StopReason::Completed | StopReason::OperatorStop => ExitCode::SUCCESS,
        StopReason::Interrupted => ExitCode::from(crate::shutdown::exit_code()),
        StopReason::VehicleNotResponding { .. } => ExitCode::from(2),
        _ => ExitCode::from(1),
    }
}

/// The state of the run between loop turns.
struct Run {
    log: DriveLog,
    session: Session<SerialConnector>,
    source: Box<dyn SetpointSource>,
    /// The operator's setpoint, overriding the source until `resume`.
    manual: Option<Setpoint>,
    speed: SpeedEstimator,
    last_pose_rx_s: Option<f64>,
    drive_start_s: Option<f64>,
    duration_s: f64,
    phase: PhaseName,
    stop_requested: bool,
    status_tty: bool,
    quiet: bool,
    last_status_s: f64,
    last_stats_s: f64,
    ap_query: Option<u8>,
    expected_ap: u8,
}

impl Run {
    fn pose_estimate(&self) -> Option<PoseEstimate> {
        let last = self.speed.last()?;
        Some(PoseEstimate {
            t_s: last.tracker_t_s,
            speed_mps: self.speed.speed_mps()?,
            heading_rad: last.heading_rad,
        })
    }

    /// A line on the terminal only (above the status line).
    fn say(&self, t_s: f64, text: &str) {
        if self.status_tty {
            eprint!("\r\x1b[2K");
        }
        eprintln!("[{t_s:8.2} s] {text}");
    }

    fn note(&mut self, t_s: f64, level: Level, text: &str) -> anyhow::Result<()> {
        if !self.quiet || level != Level::Info {
            self.say(t_s, text);
        }
        self.log.log(t_s, level, text)?;
        self.log.row(&Row {
            t_s,
            event: "log",
            state: Some(
                match level {
                    Level::Debug => "debug",
                    Level::Info => "info",
                    Level::Warning => "warning",
                    Level::Error | Level::Fatal => "error",
                }
                .into(),
            ),
            detail: text.to_string(),
            ..Row::default()
        })
    }

    fn pose(&mut self, now: f64, p: PoseSample) -> anyhow::Result<()> {
        self.speed.push(p);
        self.last_pose_rx_s = Some(now);
        self.session.pose_received(now);
        let speed = self.speed.speed_mps();
        self.log.row(&Row {
            t_s: now,
            event: "pose",
            x_m: Some(p.x_m),
            y_m: Some(p.y_m),
            heading_rad: Some(p.heading_rad),
            speed_mps: speed,
            detail: format!("tracker_t_s={}", p.tracker_t_s),
            ..Row::default()
        })?;
        self.log.scalars(
            "/drive/pose",
            now,
            &[
                ("tracker_t_s", p.tracker_t_s),
                ("x_m", p.x_m),
                ("y_m", p.y_m),
                ("heading_rad", p.heading_rad),
                ("speed_mps", speed.unwrap_or(f64::NAN)),
            ],
        )?;
        self.log.pose_world(now, p.x_m, p.y_m, p.heading_rad)
    }

    fn operator(&mut self, now: f64, line: &str) -> anyhow::Result<()> {
        let cmd = match parse_operator_line(line) {
            Ok(Some(c)) => c,
            Ok(None) => return Ok(()),
            Err(e) => return self.note(now, Level::Warning, &format!("operator: {e}")),
        };
        let base = self
            .manual
            .unwrap_or_else(|| self.session.supervisor().setpoint());
        let next = match cmd {
            OperatorCommand::Amplitude(a) => Some(Setpoint {
                amplitude_v: a,
                ..base
            }),
            OperatorCommand::Bias(b) => Some(Setpoint { bias_v: b, ..base }),
            OperatorCommand::Frequency(f) => Some(Setpoint {
                frequency_hz: f,
                ..base
            }),
            OperatorCommand::Set {
                amplitude_v,
                bias_v,
                frequency_hz,
            } => Some(Setpoint {
                amplitude_v,
                bias_v,
                frequency_hz,
            }),
            OperatorCommand::Zero => Some(Setpoint {
                amplitude_v: 0.0,
                bias_v: 0.0,
                ..base
            }),
            OperatorCommand::Resume => {
                self.manual = None;
                self.note(now, Level::Info, "operator: back to the scenario's input")?;
                None
            }
            OperatorCommand::Stop => {
                self.note(now, Level::Info, "operator: stop")?;
                self.request_stop(now, StopReason::OperatorStop);
                None
            }
        };
        if let Some(sp) = next {
            // Checked against the limits now, so a typo never reaches the vehicle.
            match DriveLimits::check(&self.session.supervisor().config().limits, &sp) {
                Ok(()) => {
                    self.manual = Some(sp);
                    self.note(
                        now,
                        Level::Info,
                        &format!(
                            "operator: A = {} V, B = {} V, f = {} Hz",
                            sp.amplitude_v, sp.bias_v, sp.frequency_hz
                        ),
                    )?;
                }
                Err(e) => self.note(now, Level::Warning, &format!("operator: {e}"))?,
            }
        }
        Ok(())
    }

    fn request_stop(&mut self, now: f64, reason: StopReason) {
        if !self.stop_requested {
            self.stop_requested = true;
            self.session.request_stop(now, reason);
        }
    }

    /// Applies the setpoint of the source or the operator.
    fn update_setpoint(&mut self, now: f64) -> anyhow::Result<()> {
        if self.stop_requested {
            return Ok(());
        }
        // Before the vehicle answers, the schedule's first setpoint is staged, so the first
        // drive command already carries it.
        let t = self.drive_start_s.map_or(0.0, |start| now - start);
        if t >= self.duration_s {
            self.note(
                now,
                Level::Info,
                &format!("scenario complete after {:.1} s of driving", t),
            )?;
            self.request_stop(now, StopReason::Completed);
            return Ok(());
        }
        let pose = self.pose_estimate();
        let sp = match self.manual {
            Some(sp) => sp,
            None => self.source.setpoint_at(t, pose.as_ref())?,
        };
        let before = self.session.supervisor().setpoint();
        if self.source.saturates() && self.manual.is_none() {
            self.session.set_setpoint_clamped(sp);
        } else if let Err(e) = self.session.set_setpoint(sp) {
            // Open-loop inputs were checked at load and operator input on entry; this is a
            // last line of defence, and the safe reaction is to end the run.
            self.note(now, Level::Error, &e.to_string())?;
            self.request_stop(
                now,
                StopReason::Error {
                    message: e.to_string(),
                },
            );
        }
        let after = self.session.supervisor().setpoint();
        if after != before {
            let origin = if self.manual.is_some() {
                "operator"
            } else {
                "scenario"
            };
            self.log.row(&Row {
                t_s: now,
                event: "setpoint",
                amplitude_v: Some(after.amplitude_v),
                bias_v: Some(after.bias_v),
                frequency_hz: Some(after.frequency_hz),
                detail: origin.into(),
                ..Row::default()
            })?;
            self.log.scalars_typed(
                "/drive/setpoint",
                now,
                &[
                    ("amplitude_v", Scalar::Real(after.amplitude_v)),
                    ("bias_v", Scalar::Real(after.bias_v)),
                    ("frequency_hz", Scalar::Real(after.frequency_hz)),
                    ("operator", Scalar::int(self.manual.is_some())),
                ],
            )?;
        }
        Ok(())
    }

    /// Logs one session event; returns the outcome when the run is over.
    fn event(&mut self, now: f64, e: SessionEvent) -> anyhow::Result<Option<ipmc_link::Outcome>> {
        match e {
            SessionEvent::Sent {
                message,
                wire_bytes,
                frame_id,
            } => {
                let (a, b, f) = match message {
                    Message::SetDrive(c) => (
                        Some(c.amplitude_v()),
                        Some(c.bias_v()),
                        Some(c.frequency_hz()),
                    ),
                    _ => (None, None, None),
                };
                self.log.row(&Row {
                    t_s: now,
                    event: message.name(),
                    seq: message.seq(),
                    amplitude_v: a,
                    bias_v: b,
                    frequency_hz: f,
                    detail: format!("{wire_bytes} bytes"),
                    ..Row::default()
                })?;
                self.log.scalars_typed(
                    "/drive/command",
                    now,
                    &[
                        ("type", Scalar::int(message.type_byte())),
                        ("seq", Scalar::Int(message.seq().map(i64::from))),
                        ("amplitude_v", Scalar::Real(a.unwrap_or(f64::NAN))),
                        ("bias_v", Scalar::Real(b.unwrap_or(f64::NAN))),
                        ("frequency_hz", Scalar::Real(f.unwrap_or(f64::NAN))),
                        ("wire_bytes", Scalar::Int(i64::try_from(wire_bytes).ok())),
                        ("frame_id", Scalar::Int(frame_id.map(i64::from))),
                    ],
                )?;
            }
            SessionEvent::Received { message } => match message {
                Message::Ack { seq } => {
                    self.log.row(&Row {
                        t_s: now,
                        event: "ack",
                        seq: Some(seq),
                        ..Row::default()
                    })?;
                    self.log
                        .scalars_typed("/drive/ack", now, &[("seq", Scalar::int(seq))])?;
                }
                Message::Telemetry(t) => {
                    self.log.row(&Row {
                        t_s: now,
                        event: "telemetry",
                        seq: Some(t.seq),
                        amplitude_v: Some(t.applied.amplitude_v()),
                        bias_v: Some(t.applied.bias_v()),
                        frequency_hz: Some(t.applied.frequency_hz()),
                        supply_v: Some(t.supply_v()),
                        state: Some(t.state.name().into()),
                        ..Row::default()
                    })?;
                    self.log.scalars_typed(
                        "/drive/telemetry",
                        now,
                        &[
                            ("seq", Scalar::int(t.seq)),
                            ("supply_v", Scalar::Real(t.supply_v())),
                            ("amplitude_v", Scalar::Real(t.applied.amplitude_v())),
                            ("bias_v", Scalar::Real(t.applied.bias_v())),
                            ("frequency_hz", Scalar::Real(t.applied.frequency_hz())),
                            ("state", Scalar::int(t.state.code())),
                        ],
                    )?;
                }
                Message::Fault { code, detail } => {
                    self.log.row(&Row {
                        t_s: now,
                        event: "fault",
                        state: Some(code.name().into()),
                        detail: format!("code {} detail {detail}", code.code()),
                        ..Row::default()
                    })?;
                    self.log.scalars_typed(
                        "/drive/fault",
                        now,
                        &[
                            ("code", Scalar::int(code.code())),
                            ("detail", Scalar::int(detail)),
                        ],
                    )?;
                    self.note(
                        now,
                        Level::Warning,
                        &format!(
                            "vehicle fault {} ({}), detail {detail}",
                            code.code(),
                            code.name()
                        ),
                    )?;
                }
                other => {
                    self.note(
                        now,
                        Level::Warning,
                        &format!("unexpected {} from the vehicle side", other.name()),
                    )?;
                }
            },
            SessionEvent::Delivery {
                frame_id,
                status,
                ok,
            } => {
                let text = if self.session.link_config().radio == RadioFamily::Zigbee {
                    ipmc_link::xbee::delivery_status_text(status)
                } else {
                    ipmc_link::xbee::tx_status_text(status)
                };
                self.log.row(&Row {
                    t_s: now,
                    event: "delivery",
                    seq: Some(u16::from(frame_id)),
                    state: Some(if ok { "ok" } else { "failed" }.into()),
                    detail: format!("status 0x{status:02X} {text}"),
                    ..Row::default()
                })?;
                self.log.scalars_typed(
                    "/drive/delivery",
                    now,
                    &[
                        ("frame_id", Scalar::int(frame_id)),
                        ("status", Scalar::int(status)),
                        ("ok", Scalar::int(ok)),
                    ],
                )?;
            }
            SessionEvent::RadioFrame { frame } => {
                let detail = match &frame {
                    Frame::AtResponse(r) => {
                        let cmd = String::from_utf8_lossy(&r.command).to_string();
                        if Some(r.frame_id) == self.ap_query && r.command == *b"AP" && r.status == 0
                        {
                            if let Some(&ap) = r.data.first() {
                                if ap != self.expected_ap {
                                    self.note(
                                        now,
                                        Level::Warning,
                                        &format!(
                                            "the radio reports AP = {ap} but --api expects AP = {}; frames will not decode until they match",
                                            self.expected_ap
                                        ),
                                    )?;
                                }
                            }
                        }
                        format!(
                            "AT {cmd} status {} value {}",
                            r.status,
                            ipmc_link::hex(&r.data)
                        )
                    }
                    other => format!("frame type 0x{:02X}", other.frame_type()),
                };
                self.log.row(&Row {
                    t_s: now,
                    event: "radio",
                    detail,
                    ..Row::default()
                })?;
            }
            SessionEvent::Undecodable { error } => {
                self.log.row(&Row {
                    t_s: now,
                    event: "undecodable",
                    detail: error.clone(),
                    ..Row::default()
                })?;
                self.log.log(now, Level::Warning, &error)?;
            }
            SessionEvent::SendFailed { message, error } => {
                self.log.row(&Row {
                    t_s: now,
                    event: "send_failed",
                    seq: message.seq(),
                    detail: error.clone(),
                    ..Row::default()
                })?;
                self.log.log(
                    now,
                    Level::Warning,
                    &format!("sending {}: {error}", message.name()),
                )?;
            }
            SessionEvent::LinkLost { error } => {
                self.note(
                    now,
                    Level::Error,
                    &format!("port lost: {error}; reopening with backoff (the vehicle's watchdog stops it within 1 s)"),
                )?;
            }
            SessionEvent::LinkRestored => {
                self.note(
                    now,
                    Level::Warning,
                    "port reopened; stopping the vehicle before resuming",
                )?;
            }
            SessionEvent::Warning(w) => {
                // The logs keep the JSON (for scripts); the terminal gets a sentence.
                let json = serde_json::to_string(&w).unwrap_or_default();
                self.log.row(&Row {
                    t_s: now,
                    event: "warning",
                    detail: json.clone(),
                    ..Row::default()
                })?;
                self.log.log(now, Level::Warning, &json)?;
                if !matches!(w, ipmc_link::Warning::AckMissed { .. }) {
                    self.say(now, &format!("warning: {w}"));
                }
            }
            SessionEvent::Finished(outcome) => return Ok(Some(outcome)),
        }
        Ok(None)
    }

    fn stats(&mut self, now: f64) -> anyhow::Result<()> {
        let stats = self.session.stats();
        let count = |n: u64| Scalar::Int(i64::try_from(n).ok());
        self.log.scalars_typed(
            "/drive/link_stats",
            now,
            &[
                ("commands_sent", count(stats.supervisor.commands_sent)),
                ("acks", count(stats.supervisor.acks)),
                ("acks_missed", count(stats.supervisor.acks_missed)),
                (
                    "ack_latency_mean_s",
                    Scalar::Real(stats.supervisor.ack_latency_mean_s),
                ),
                (
                    "ack_latency_max_s",
                    Scalar::Real(stats.supervisor.ack_latency_max_s),
                ),
                ("telemetry", count(stats.supervisor.telemetry)),
                ("stale_telemetry", count(stats.stale_telemetry)),
                ("stale_bytes_discarded", count(stats.stale_bytes_discarded)),
                ("bytes_in", count(stats.codec.bytes_in())),
                ("bytes_out", count(stats.codec.bytes_out)),
                ("bytes_discarded", count(stats.codec.bytes_discarded())),
                ("frames_rejected", count(stats.codec.frames_rejected())),
                ("bad_checksum", count(stats.codec.api.bad_checksum)),
                ("bad_crc", count(stats.codec.transparent.bad_crc)),
                ("undecodable_payloads", count(stats.undecodable_payloads)),
                ("delivery_failures", count(stats.codec.delivery_failures)),
                ("send_failures", count(stats.send_failures)),
                ("disconnects", count(stats.supervisor.disconnects)),
                ("reconnects", count(stats.supervisor.reconnects)),
            ],
        )?;
        self.log.row(&Row {
            t_s: now,
            event: "link_stats",
            detail: format!(
                "sent={} acks={} missed={} latency_mean_ms={:.1} latency_max_ms={:.1} rx_bytes={} dropped_bytes={} rejected_frames={} undecodable={} telemetry={} reconnects={}",
                stats.supervisor.commands_sent,
                stats.supervisor.acks,
                stats.supervisor.acks_missed,
                stats.supervisor.ack_latency_mean_s * 1e3,
                stats.supervisor.ack_latency_max_s * 1e3,
                stats.codec.bytes_in(),
                stats.codec.bytes_discarded(),
                stats.codec.frames_rejected(),
                stats.undecodable_payloads,
                stats.supervisor.telemetry,
                stats.supervisor.reconnects,
            ),
            ..Row::default()
        })?;
        self.log.flush()
    }

    fn status_line(&mut self, now: f64) {
        if self.quiet || !self.status_tty {
            return;
        }
        let sp = self.session.supervisor().setpoint();
        let stats = self.session.stats();
        let vehicle = self
            .session
            .supervisor()
            .last_telemetry()
            .map(|t| format!("{} {:.2} V", t.state.name(), t.supply_v()))
            .unwrap_or_else(|| "no telemetry".into());
        let pose = match (self.last_pose_rx_s, self.speed.speed_mps()) {
            (Some(t), Some(v)) => format!("pose {:.1} s ago, {:.1} mm/s", now - t, v * 1e3),
            (Some(t), None) => format!("pose {:.1} s ago", now - t),
            _ => "no pose".into(),
        };
        eprint!(
            "\r\x1b[2K{now:7.1} s {:?} A={:.2} B={:+.2} f={:.2} | ack {:.0} ms, {} missed | {} B dropped | {pose} | vehicle {vehicle}",
            self.phase,
            sp.amplitude_v,
            sp.bias_v,
            sp.frequency_hz,
            stats.supervisor.ack_latency_mean_s * 1e3,
            stats.supervisor.acks_missed,
            stats.codec.bytes_discarded(),
        );
        let _ = std::io::stderr().flush();
    }
}

/// Runs `ipmc drive`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // Everything that can be checked is checked before the port is opened.
    let scenario = crate::scenario::load(Some(&args.scenario), &args.sets)?;
    let limits = DriveLimits {
        max_amplitude_v: args.max_amplitude,
        max_abs_bias_v: args.max_bias,
        max_peak_v: args.max_peak,
        ..DriveLimits::default()
    };
    limits
        .validate()
        .context("--max-amplitude/--max-bias/--max-peak")?;
    let source: Box<dyn SetpointSource> = Box::new(
        OpenLoop::from_input(&scenario.file.input, &limits)
            .with_context(|| format!("{}", args.scenario.display()))?,
    );
    let duration_s = args.duration.unwrap_or(scenario.file.duration_s);
    if !(duration_s > 0.0 && duration_s.is_finite()) {
        return Err(anyhow!(
            "--duration {duration_s}: must be a positive number of seconds"
        ));
    }
    let supervisor = SupervisorConfig {
        limits,
        keepalive_period_s: args.keepalive,
        max_ack_silence_s: args.ack_silence,
        handshake_timeout_s: args.handshake_timeout,
        pose_timeout_s: args.pose.as_ref().map(|_| args.pose_timeout),
        reconnect_timeout_s: args.reconnect_timeout,
        ..SupervisorConfig::default()
    };
    supervisor.validate().context("drive timing options")?;
    let mut link = LinkConfig::new(args.api, args.radio);
    link.destination64 = args.dest.unwrap_or(BROADCAST_64);
    link.destination16 = args.dest16.unwrap_or(UNKNOWN_16);

    // Pose sources.
    let mut replay = None;
    let mut udp_rx = None;
    match &args.pose {
        Some(PoseSpec::Udp(addr)) => udp_rx = Some(pose::spawn_udp(*addr)?),
        Some(PoseSpec::Csv(path)) => replay = Some(Replay::load(path)?),
        Some(PoseSpec::Stdin) | None => {}
    }
    let pose_from_stdin = matches!(args.pose, Some(PoseSpec::Stdin));
    let stdin_rx = (!args.no_stdin || pose_from_stdin).then(spawn_stdin);

    // The port: a missing one is a clear error before anything else happens.
    let serial = SerialConfig::new(&args.port, args.baud);
    let transport = SerialTransport::open(&serial)?;
    let clock = MonotonicClock::new();
    let start_wall = std::time::SystemTime::now();
    let session = Session::new(
        SerialConnector::new(serial),
        transport,
        link,
        supervisor,
        clock.now_s(),
    )?;

    let comments = vec![
        format!("ipmc {} drive", env!("CARGO_PKG_VERSION")),
        format!("scenario: {}", scenario.source),
        format!(
            "port: {} at {} baud, api {}, radio {:?}, dest {:016X}",
            args.port,
            args.baud,
            args.api.cli_name(),
            args.radio,
            link.destination64
        ),
        format!("input: {}", source.describe()),
        format!(
            "limits: amplitude <= {} V, |bias| <= {} V, peak <= {} V",
            limits.max_amplitude_v, limits.max_abs_bias_v, limits.max_peak_v
        ),
    ];
    let log = DriveLog::create(
        args.out.as_deref(),
        args.mcap.as_deref(),
        start_wall,
        &comments,
    )?;

    // The first Ctrl-C (or SIGTERM) stops the vehicle and ends the run cleanly; a second one
    // exits at once (the firmware watchdog then stops the vehicle within a second).
    let interrupted = crate::shutdown::install();

    let status_tty = std::io::stderr().is_terminal();
    let mut run = Run {
        log,
        session,
        source,
        manual: None,
        speed: SpeedEstimator::new(1.0),
        last_pose_rx_s: None,
        drive_start_s: None,
        duration_s,
        phase: PhaseName::Handshake,
        stop_requested: false,
        status_tty,
        quiet: args.quiet,
        last_status_s: 0.0,
        last_stats_s: 0.0,
        ap_query: None,
        expected_ap: args.api.ap_parameter(),
    };
    if !matches!(args.api, LinkMode::Transparent) {
        run.ap_query = run.session.query_radio(*b"AP");
    }
    run.note(
        clock.now_s(),
        Level::Info,
        &format!("{} open; waiting for the vehicle to answer", args.port),
    )?;

    let result = drive_loop(
        &mut run,
        &clock,
        &interrupted,
        stdin_rx,
        udp_rx,
        replay,
        pose_from_stdin,
    );
    if run.status_tty && !run.quiet {
        eprintln!();
    }
    let now = clock.now_s();
    let outcome = match result {
        Ok(o) => o,
        Err(e) => {
            // A local error after the port opened: the supervisor could not finish; the logs
            // still close cleanly and the watchdog stops the vehicle.
            let _ = run.note(now, Level::Error, &format!("{e:#}"));
            run.log.finish()?;
            return Err(e);
        }
    };
    let stats = run.session.stats();
    run.stats(now)?;
    run.log.row(&Row {
        t_s: outcome.t_s,
        event: "finished",
        state: Some(outcome.reason.code().into()),
        detail: format!(
            "{}; stop {} after {} attempt(s)",
            outcome.reason,
            if outcome.stop_confirmed {
                "acknowledged"
            } else {
                "NOT acknowledged (the vehicle's watchdog stops it within 1 s)"
            },
            outcome.stop_attempts
        ),
        ..Row::default()
    })?;
    run.log.scalars_typed(
        "/drive/outcome",
        outcome.t_s,
        &[
            ("stop_confirmed", Scalar::int(outcome.stop_confirmed)),
            ("stop_attempts", Scalar::int(outcome.stop_attempts)),
            ("success", Scalar::int(outcome.reason.is_success())),
        ],
    )?;
    let details = serde_json::to_string(&outcome.reason)?;
    run.log.metadata(
        "outcome",
        &[
            ("reason", outcome.reason.code()),
            ("message", &outcome.reason.to_string()),
            (
                "stop_confirmed",
                if outcome.stop_confirmed {
                    "true"
                } else {
                    "false"
                },
            ),
            ("details", &details),
        ],
    )?;
    run.log.log(
        outcome.t_s,
        if outcome.reason.is_success() {
            Level::Info
        } else {
            Level::Error
        },
        &format!(
            "run finished: reason={}: {}",
            outcome.reason.code(),
            outcome.reason
        ),
    )?;
    let rows = run.log.rows();
    run.log.finish()?;

    println!("ipmc drive: {} ({})", outcome.reason, outcome.reason.code());
    println!(
        "  stop {} after {} attempt(s) at t = {:.2} s",
        if outcome.stop_confirmed {
            "acknowledged"
        } else {
            "NOT acknowledged: the vehicle's watchdog cuts the fin within 1 s of the last command"
        },
        outcome.stop_attempts,
        outcome.t_s
    );
    println!(
        "  commands {}  acks {}  missed {}  ack latency mean {:.1} ms max {:.1} ms  telemetry {}",
        stats.supervisor.commands_sent,
        stats.supervisor.acks,
        stats.supervisor.acks_missed,
        stats.supervisor.ack_latency_mean_s * 1e3,
        stats.supervisor.ack_latency_max_s * 1e3,
        stats.supervisor.telemetry
    );
    println!(
        "  link: {} bytes in, {} dropped, {} frames rejected, {} undecodable payloads, {} delivery failures, {} reconnects",
        stats.codec.bytes_in(),
        stats.codec.bytes_discarded(),
        stats.codec.frames_rejected(),
        stats.undecodable_payloads,
        stats.codec.delivery_failures,
        stats.supervisor.reconnects
    );
    if stats.stale_bytes_discarded > 0 || stats.stale_telemetry > 0 {
        println!(
            "  stale: {} bytes waiting in the port on open discarded, {} telemetry frames of an earlier run ignored",
            stats.stale_bytes_discarded, stats.stale_telemetry
        );
    }
    if let Some(p) = &args.out {
        println!("  wrote {} ({rows} rows)", p.display());
    }
    if let Some(p) = &args.mcap {
        println!("  wrote {}", p.display());
    }
    Ok(exit_code(&outcome.reason))
}

/// The loop, until the supervisor reports the end of the run.
fn drive_loop(
    run: &mut Run,
    clock: &MonotonicClock,
    interrupted: &AtomicBool,
    stdin_rx: Option<Receiver<String>>,
    udp_rx: Option<Receiver<PoseMsg>>,
    mut replay: Option<Replay>,
    pose_from_stdin: bool,
) -> anyhow::Result<ipmc_link::Outcome> {
    let mut stdin_rx = stdin_rx;
    let mut udp_rx = udp_rx;
    loop {
        let now = clock.now_s();
        if interrupted.load(Ordering::SeqCst) && !run.stop_requested {
            run.note(now, Level::Warning, "interrupted: stopping the vehicle")?;
            run.request_stop(now, StopReason::Interrupted);
        }
        if let Some(rx) = stdin_rx.as_ref() {
            loop {
                match rx.try_recv() {
                    Ok(line) => {
                        if pose_from_stdin && looks_like_pose(&line) {
                            match parse_pose_line(&line) {
                                Ok(p) => run.pose(now, p)?,
                                Err(e) => {
                                    run.note(now, Level::Warning, &format!("pose on stdin: {e}"))?
                                }
                            }
                        } else {
                            run.operator(now, &line)?;
                        }
                    }
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => {
                        stdin_rx = None;
                        break;
                    }
                }
            }
        }
        if let Some(rx) = udp_rx.as_ref() {
            loop {
                match rx.try_recv() {
                    Ok(PoseMsg::Pose(p)) => run.pose(now, p)?,
                    Ok(PoseMsg::Bad(e)) => run.note(now, Level::Warning, &format!("pose: {e}"))?,
                    Ok(PoseMsg::Idle) => {}
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => {
                        udp_rx = None;
                        break;
                    }
                }
            }
        }
        if let (Some(r), Some(start)) = (replay.as_mut(), run.drive_start_s) {
            for p in r.due(now - start) {
                run.pose(now, p)?;
            }
        }
        if let Err(e) = run.update_setpoint(now) {
            run.note(now, Level::Error, &format!("{e:#}"))?;
            run.request_stop(
                now,
                StopReason::Error {
                    message: format!("{e:#}"),
                },
            );
        }
        let events = run.session.step(now);
        for e in events {
            if let Some(outcome) = run.event(now, e)? {
                return Ok(outcome);
            }
        }
        let phase = run.session.phase();
        if phase != run.phase {
            run.phase = phase;
            if phase == PhaseName::Driving && run.drive_start_s.is_none() {
                run.drive_start_s = Some(now);
                run.note(now, Level::Info, "vehicle answered; driving")?;
            } else {
                run.note(now, Level::Info, &format!("phase: {phase:?}"))?;
            }
        }
        if now - run.last_stats_s >= 1.0 {
            run.last_stats_s = now;
            run.stats(now)?;
        }
        if now - run.last_status_s >= 0.2 {
            run.last_status_s = now;
            run.status_line(now);
        }
    }
}
