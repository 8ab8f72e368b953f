//! The state of one `ipmc drive` run between loop turns, and how it reacts to what arrives:
//! session events of the vehicle link, poses of the tracker, operator lines from standard
//! input; it applies the setpoints, writes the CSV and MCAP logs and draws the status line.

use std::io::Write;

use ipmc_link::transport::SerialConnector;
use ipmc_link::xbee::Frame;
use ipmc_link::{
    DriveLimits, Message, PhaseName, RadioFamily, Session, SessionEvent, Setpoint, StopReason,
};

use super::log::{DriveLog, Row};
use super::operator::{parse_operator_line, OperatorCommand};
use super::pose::{PoseSample, SpeedEstimator};
use super::source::{PoseEstimate, SetpointSource};
use crate::mcap_log::{LogLevel as Level, Scalar};

/// The state of the run between loop turns.
pub(super) struct Run {
    pub(super) log: DriveLog,
    pub(super) session: Session<SerialConnector>,
    pub(super) source: Box<dyn SetpointSource>,
    /// The operator's setpoint, overriding the source until `resume`.
    pub(super) manual: Option<Setpoint>,
    pub(super) speed: SpeedEstimator,
    pub(super) last_pose_rx_s: Option<f64>,
    pub(super) drive_start_s: Option<f64>,
    pub(super) duration_s: f64,
    pub(super) phase: PhaseName,
    pub(super) stop_requested: bool,
    pub(super) status_tty: bool,
    pub(super) quiet: bool,
    pub(super) last_status_s: f64,
    pub(super) last_stats_s: f64,
    pub(super) ap_query: Option<u8>,
    pub(super) expected_ap: u8,
}

impl Run {
    pub(super) fn pose_estimate(&self) -> Option<PoseEstimate> {
        let last = self.speed.last()?;
        Some(PoseEstimate {
            t_s: last.tracker_t_s,
            speed_mps: self.speed.speed_mps()?,
            heading_rad: last.heading_rad,
        })
    }

    /// A line on the terminal only (above the status line).
    pub(super) fn say(&self, t_s: f64, text: &str) {
        if self.status_tty {
            eprint!("\r\x1b[2K");
        }
        eprintln!("[{t_s:8.2} s] {text}");
    }

    pub(super) fn note(&mut self, t_s: f64, level: Level, text: &str) -> anyhow::Result<()> {
        if !self.quiet || level != Level::Info {
            self.say(t_s, text);
        }
        self.log.log(t_s, level, text)?;
        self.log.row(&Row {
            t_s,
            event: "log",
            state: Some(
                match level {
                    Level::Info => "info",
                    Level::Warning => "warning",
                    Level::Error => "error",
                }
                .into(),
            ),
            detail: text.to_string(),
            ..Row::default()
        })
    }

    pub(super) fn pose(&mut self, now: f64, p: PoseSample) -> anyhow::Result<()> {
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

    pub(super) fn operator(&mut self, now: f64, line: &str) -> anyhow::Result<()> {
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

    pub(super) fn request_stop(&mut self, now: f64, reason: StopReason) {
        if !self.stop_requested {
            self.stop_requested = true;
            self.session.request_stop(now, reason);
        }
    }

    /// Applies the setpoint of the source or the operator.
    pub(super) fn update_setpoint(&mut self, now: f64) -> anyhow::Result<()> {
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
        if let Err(e) = self.session.set_setpoint(sp) {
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
    pub(super) fn event(
        &mut self,
        now: f64,
        e: SessionEvent,
    ) -> anyhow::Result<Option<ipmc_link::Outcome>> {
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

    pub(super) fn stats(&mut self, now: f64) -> anyhow::Result<()> {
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

    pub(super) fn status_line(&mut self, now: f64) {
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
