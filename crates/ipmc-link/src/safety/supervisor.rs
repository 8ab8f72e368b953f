//! The drive loop's safety state machine: pure logic, time passed in by the caller.
//!
//! ```text
//!            ack of a Ping                          Ctrl-C, error, pose silence,
//! Handshake ---------------> Driving -------------> missing acks, vehicle fault --> Stopping --> Done
//!     |  no ack in time          |  port lost                                      ^  (Stop sent until
//!     +------------------------->|-----------> Reconnecting --reopened--> Stopping  |   acked or attempts
//!                                 (vehicle stopped by its watchdog)  (resync, then  |   exhausted)
//!                                                                     resume) ------+
//! ```
//!
//! - Limits are checked when a setpoint is set, before anything is encoded; a rejected setpoint
//!   leaves the previous one in force.
//! - While driving, the setpoint is resent every `keepalive_period_s` (the firmware's 1 s
//!   watchdog needs a steady stream) and whenever it changes. Each command carries a sequence
//!   number; acks are matched against them and their latency measured.
//! - Every way out sends Stop, retried every `stop_retry_period_s` until it is acknowledged or
//!   `stop_attempts` are used; only then is [`Action::Exit`] returned with the reason.
//! - When the port disappears the vehicle cannot be reached, so its firmware watchdog stops it
//!   within a second; the supervisor reopens the port with exponential backoff, sends Stop
//!   first thing after reopening, and resumes driving only once that Stop was acknowledged.

use std::collections::VecDeque;
use std::fmt;

use serde::Serialize;

use super::limits::{DriveLimits, Setpoint};
use crate::error::LinkError;
use crate::protocol::{FaultCode, Message, SetDrive, Telemetry};

/// Timing and safety parameters of the supervisor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupervisorConfig {
    /// Setpoint limits, checked before anything is sent.
    pub limits: DriveLimits,
    /// Period of setpoint resends while driving, s. Default 0.2: five chances per 1 s
    /// firmware watchdog period.
    pub keepalive_period_s: f64,
    /// A command without ack after this long counts as missed, s. Default 0.5.
    pub ack_timeout_s: f64,
    /// Stop the run when no ack has arrived for this long, s. Default 2.0.
    pub max_ack_silence_s: f64,
    /// The vehicle must answer a Ping within this long after start, s. Default 3.0.
    pub handshake_timeout_s: f64,
    /// Stop the run when the pose source is silent for this long, s; `None` (the default)
    /// when there is no pose source.
    pub pose_timeout_s: Option<f64>,
    /// Period of Stop retries, s. Default 0.1.
    pub stop_retry_period_s: f64,
    /// Number of Stop sends before giving up. Default 10.
    pub stop_attempts: u32,
    /// First delay before reopening a lost port, s; doubles each failure. Default 0.25.
    pub reconnect_initial_backoff_s: f64,
    /// Largest delay between reopening attempts, s. Default 2.0.
    pub reconnect_max_backoff_s: f64,
    /// Give up reopening after this long, s; 0 ends the run at once. Default 30.
    pub reconnect_timeout_s: f64,
    /// After a successful reconnect (and an acknowledged Stop), resume the setpoint (default
    /// true) or end the run.
    pub resume_after_reconnect: bool,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        SupervisorConfig {
            limits: DriveLimits::default(),
            keepalive_period_s: 0.2,
            ack_timeout_s: 0.5,
            max_ack_silence_s: 2.0,
            handshake_timeout_s: 3.0,
            pose_timeout_s: None,
            stop_retry_period_s: 0.1,
            stop_attempts: 10,
            reconnect_initial_backoff_s: 0.25,
            reconnect_max_backoff_s: 2.0,
            reconnect_timeout_s: 30.0,
            resume_after_reconnect: true,
        }
    }
}

impl SupervisorConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), LinkError> {
        self.limits.validate()?;
        let positive = [
            ("keepalive_period_s", self.keepalive_period_s),
            ("ack_timeout_s", self.ack_timeout_s),
            ("max_ack_silence_s", self.max_ack_silence_s),
            ("handshake_timeout_s", self.handshake_timeout_s),
            ("stop_retry_period_s", self.stop_retry_period_s),
            (
                "reconnect_initial_backoff_s",
                self.reconnect_initial_backoff_s,
            ),
            ("reconnect_max_backoff_s", self.reconnect_max_backoff_s),
        ];
        for (field, value) in positive {
            if !(value > 0.0 && value.is_finite()) {
                return Err(LinkError::Config {
                    field,
                    value: format!("{value}"),
                    reason: "must be a positive number of seconds".into(),
                });
            }
        }
        if self.keepalive_period_s >= 1.0 {
            return Err(LinkError::Config {
                field: "keepalive_period_s",
                value: format!("{}", self.keepalive_period_s),
                reason: "must be well below the firmware's 1 s watchdog, or the vehicle stops itself between commands; use 0.2".into(),
            });
        }
        if let Some(t) = self.pose_timeout_s {
            if !(t > 0.0 && t.is_finite()) {
                return Err(LinkError::Config {
                    field: "pose_timeout_s",
                    value: format!("{t}"),
                    reason: "must be a positive number of seconds".into(),
                });
            }
        }
        if self.reconnect_timeout_s.is_nan() || self.reconnect_timeout_s < 0.0 {
            return Err(LinkError::Config {
                field: "reconnect_timeout_s",
                value: format!("{}", self.reconnect_timeout_s),
                reason: "must be zero (no reconnect) or a positive number of seconds".into(),
            });
        }
        if self.stop_attempts == 0 {
            return Err(LinkError::Config {
                field: "stop_attempts",
                value: "0".into(),
                reason: "at least one Stop must be sent".into(),
            });
        }
        Ok(())
    }
}

/// Why a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum StopReason {
    /// The scenario's input schedule ended.
    Completed,
    /// The operator typed `stop` or `quit`.
    OperatorStop,
    /// Ctrl-C or SIGTERM.
    Interrupted,
    /// A local error (log file, pose source, controller).
    Error {
        /// What failed.
        message: String,
    },
    /// The pose source was silent for too long.
    PoseTimeout {
        /// How long it had been silent, s.
        silent_s: f64,
    },
    /// The vehicle stopped acknowledging commands.
    MissingAcks {
        /// How long since the last ack, s.
        silent_s: f64,
        /// Commands sent without an ack since then.
        unacked: u32,
    },
    /// The vehicle never answered the start-up Ping.
    VehicleNotResponding {
        /// How long we waited, s.
        waited_s: f64,
    },
    /// The vehicle reported a fault.
    VehicleFault {
        /// The fault code.
        code: u8,
        /// Its name.
        name: String,
        /// The code-specific detail.
        detail: u16,
    },
    /// The port disappeared and could not be reopened in time.
    PortLost {
        /// How long we tried, s.
        after_s: f64,
        /// The last error.
        error: String,
    },
}

impl StopReason {
    /// A stable short name for logs and tests (`completed`, `pose_timeout`, ...).
    pub fn code(&self) -> &'static str {
        match self {
            StopReason::Completed => "completed",
            StopReason::OperatorStop => "operator_stop",
            StopReason::Interrupted => "interrupted",
            StopReason::Error { .. } => "error",
            StopReason::PoseTimeout { .. } => "pose_timeout",
            StopReason::MissingAcks { .. } => "missing_acks",
            StopReason::VehicleNotResponding { .. } => "vehicle_not_responding",
            StopReason::VehicleFault { .. } => "vehicle_fault",
            StopReason::PortLost { .. } => "port_lost",
        }
    }

    /// Whether the run ended as planned.
    pub fn is_success(&self) -> bool {
        matches!(self, StopReason::Completed | StopReason::OperatorStop)
    }
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::Completed => write!(f, "the scenario's input schedule completed"),
            StopReason::OperatorStop => write!(f, "stopped by the operator"),
            StopReason::Interrupted => write!(f, "interrupted (Ctrl-C)"),
            StopReason::Error { message } => write!(f, "error: {message}"),
            StopReason::PoseTimeout { silent_s } => {
                write!(f, "pose source silent for {silent_s:.2} s (camera or tracker stopped?)")
            }
            StopReason::MissingAcks { silent_s, unacked } => write!(
                f,
                "no ack from the vehicle for {silent_s:.2} s ({unacked} commands unacknowledged): out of range, powered off, or wrong --api/--dest?"
            ),
            StopReason::VehicleNotResponding { waited_s } => write!(
                f,
                "the vehicle did not answer a ping within {waited_s:.2} s: check that it is powered, that both radios share PAN id and channel, and --api/--baud/--dest"
            ),
            StopReason::VehicleFault { name, detail, code } => {
                write!(f, "vehicle fault {code} ({name}, detail {detail})")
            }
            StopReason::PortLost { after_s, error } => {
                write!(f, "serial port lost and not back after {after_s:.2} s: {error}")
            }
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// Why.
    pub reason: StopReason,
    /// When, s.
    pub t_s: f64,
    /// Whether the vehicle acknowledged a Stop; if not, its firmware watchdog stops it within
    /// 1 s of the last command.
    pub stop_confirmed: bool,
    /// Stop messages sent during the final stop.
    pub stop_attempts: u32,
}

/// Something the caller should know about, not a reason to stop.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "warning", rename_all = "snake_case")]
pub enum Warning {
    /// A command got no ack within the ack timeout.
    AckMissed {
        /// Its sequence number.
        seq: u16,
        /// Its message name.
        command: String,
    },
    /// The vehicle's watchdog zeroed the output (commands were lost for a second).
    WatchdogTripped {
        /// The last sequence number it had seen.
        last_seq: u16,
    },
    /// A message that makes no sense in this direction or state.
    Unexpected {
        /// Its name.
        message: String,
    },
    /// The port could not be reopened this time.
    ReconnectFailed {
        /// The error.
        error: String,
        /// Seconds until the next attempt.
        retry_in_s: f64,
    },
}

impl std::fmt::Display for Warning {
    /// One readable line for the terminal; the log keeps the JSON of the value.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Warning::AckMissed { seq, command } => {
                write!(f, "no ack for {command} #{seq} within the ack timeout")
            }
            Warning::WatchdogTripped { last_seq } => write!(
                f,
                "the vehicle's watchdog cut the fin to 0 V (last command it saw: #{last_seq}); the next command revives it"
            ),
            Warning::Unexpected { message } => write!(f, "unexpected message: {message}"),
            Warning::ReconnectFailed { error, retry_in_s } => write!(
                f,
                "reopening the port failed ({error}); retrying in {retry_in_s:.2} s"
            ),
        }
    }
}

/// What the caller must do.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Encode and send this message.
    Send(Message),
    /// Try to reopen the port, then report with [`Supervisor::reconnected`] or
    /// [`Supervisor::reconnect_failed`].
    Reconnect,
    /// Log this.
    Warn(Warning),
    /// The run is over.
    Exit(Outcome),
}

/// The supervisor's phase, for status lines and logs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PhaseName {
    /// Waiting for the vehicle's first ack.
    Handshake,
    /// Sending setpoints.
    Driving,
    /// Sending Stop.
    Stopping,
    /// Reopening the port.
    Reconnecting,
    /// Over.
    Done,
}

/// Counters of the supervisor, for the log.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct SupervisorStats {
    /// Commands sent (SetDrive, Stop, Ping).
    pub commands_sent: u64,
    /// Acks matched to a command.
    pub acks: u64,
    /// Acks that matched no outstanding command (late or duplicate).
    pub acks_unmatched: u64,
    /// Commands whose ack did not come within the ack timeout.
    pub acks_missed: u64,
    /// Mean ack latency, s.
    pub ack_latency_mean_s: f64,
    /// Largest ack latency, s.
    pub ack_latency_max_s: f64,
    /// Telemetry messages received.
    pub telemetry: u64,
    /// Faults reported by the vehicle.
    pub faults: u64,
    /// Setpoints rejected by the limits.
    pub setpoints_rejected: u64,
    /// Port losses.
    pub disconnects: u64,
    /// Successful reopenings.
    pub reconnects: u64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum AfterStop {
    Exit,
    /// Resynchronising after a reconnect; resume driving once the Stop is acknowledged.
    Resume,
}

#[derive(Debug, Clone, PartialEq)]
enum Phase {
    Handshake {
        since_s: f64,
        next_ping_s: f64,
    },
    Driving {
        next_keepalive_s: f64,
    },
    Stopping {
        reason: StopReason,
        then: AfterStop,
        next_send_s: f64,
        attempts: u32,
    },
    Reconnecting {
        lost_s: f64,
        next_attempt_s: f64,
        backoff_s: f64,
        error: String,
        awaiting_result: bool,
    },
    Done,
}

#[derive(Debug, Clone, Copy)]
struct Pending {
    seq: u16,
    sent_s: f64,
    message: Message,
}

/// The safety state machine of `ipmc drive`.
#[derive(Debug, Clone)]
pub struct Supervisor {
    config: SupervisorConfig,
    phase: Phase,
    setpoint: Setpoint,
    setpoint_dirty: bool,
    next_seq: u16,
    /// Sequence numbers handed out so far.
    seqs_taken: u64,
    outstanding: VecDeque<Pending>,
    /// Sequence numbers of the Stops sent in the current stopping phase.
    stop_seqs: Vec<u16>,
    /// Sequence numbers of the handshake Pings.
    ping_seqs: Vec<u16>,
    last_ack_s: f64,
    unacked_since_last_ack: u32,
    last_pose_s: f64,
    last_telemetry: Option<Telemetry>,
    stats: SupervisorStats,
    latency_sum_s: f64,
    actions: Vec<Action>,
}

impl Supervisor {
    /// A supervisor starting its handshake at `now_s`.
    pub fn new(config: SupervisorConfig, now_s: f64) -> Result<Self, LinkError> {
        config.validate()?;
        Ok(Supervisor {
            config,
            phase: Phase::Handshake {
                since_s: now_s,
                next_ping_s: now_s,
            },
            setpoint: Setpoint::OFF,
            setpoint_dirty: true,
            next_seq: 1,
            seqs_taken: 0,
            outstanding: VecDeque::new(),
            stop_seqs: Vec::new(),
            ping_seqs: Vec::new(),
            last_ack_s: now_s,
            unacked_since_last_ack: 0,
            last_pose_s: now_s,
            last_telemetry: None,
            stats: SupervisorStats::default(),
            latency_sum_s: 0.0,
            actions: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SupervisorConfig {
        &self.config
    }

    /// The current phase.
    pub fn phase(&self) -> PhaseName {
        match self.phase {
            Phase::Handshake { .. } => PhaseName::Handshake,
            Phase::Driving { .. } => PhaseName::Driving,
            Phase::Stopping { .. } => PhaseName::Stopping,
            Phase::Reconnecting { .. } => PhaseName::Reconnecting,
            Phase::Done => PhaseName::Done,
        }
    }

    /// Whether the run is over.
    pub fn is_done(&self) -> bool {
        self.phase == Phase::Done
    }

    /// The setpoint in force.
    pub fn setpoint(&self) -> Setpoint {
        self.setpoint
    }

    /// The last telemetry received.
    pub fn last_telemetry(&self) -> Option<Telemetry> {
        self.last_telemetry
    }

    /// Counters.
    pub fn stats(&self) -> SupervisorStats {
        let mut s = self.stats;
        s.ack_latency_mean_s = if s.acks > 0 {
            self.latency_sum_s / s.acks as f64
        } else {
            0.0
        };
        s
    }

    /// Sets a new setpoint after checking it against the limits. On error nothing changes.
    pub fn set_setpoint(&mut self, setpoint: Setpoint) -> Result<(), LinkError> {
        if let Err(e) = self
            .config
            .limits
            .check(&setpoint)
            .and_then(|()| setpoint.waveform().map(|_| ()))
        {
            self.stats.setpoints_rejected += 1;
            return Err(e);
        }
        if setpoint != self.setpoint {
            self.setpoint = setpoint;
            self.setpoint_dirty = true;
        }
        Ok(())
    }

    /// Saturates `setpoint` to the limits (for controller outputs) and sets it; returns the
    /// setpoint actually in force.
    pub fn set_setpoint_clamped(&mut self, setpoint: Setpoint) -> Setpoint {
        let clamped = self.config.limits.clamp(setpoint);
        // A clamped setpoint is within the limits by construction; if it were not, the
        // previous setpoint stays, which is the safe choice.
        let _ = self.set_setpoint(clamped);
        self.setpoint
    }

    /// A pose arrived from the tracker.
    pub fn pose_received(&mut self, now_s: f64) {
        self.last_pose_s = now_s;
    }

    /// Ends the run: Stop is sent (retried) and then [`Action::Exit`] carries `reason`.
    pub fn request_stop(&mut self, now_s: f64, reason: StopReason) {
        match &mut self.phase {
            Phase::Handshake { .. } | Phase::Driving { .. } => {
                self.begin_stop(now_s, reason, AfterStop::Exit)
            }
            Phase::Stopping {
                then, reason: r, ..
            } => {
                if *then == AfterStop::Resume {
                    *then = AfterStop::Exit;
                    *r = reason;
                }
            }
            Phase::Reconnecting { .. } => {
                // Nothing can be sent; the firmware watchdog has already stopped the vehicle.
                self.finish(now_s, reason, false, 0);
            }
            Phase::Done => {}
        }
    }

    /// A message arrived from the vehicle.
    pub fn handle_message(&mut self, now_s: f64, message: &Message) {
        match *message {
            Message::Ack { seq } => self.handle_ack(now_s, seq),
            Message::Telemetry(t) => {
                self.stats.telemetry += 1;
                self.last_telemetry = Some(t);
            }
            Message::Fault { code, detail } => {
                self.stats.faults += 1;
                if code == FaultCode::WatchdogTimeout {
                    // The vehicle coasted at 0 V for a moment; the next command revives it and
                    // the ack-silence limit catches a link that stays dead.
                    self.actions
                        .push(Action::Warn(Warning::WatchdogTripped { last_seq: detail }));
                } else if matches!(self.phase, Phase::Handshake { .. } | Phase::Driving { .. }) {
                    self.begin_stop(
                        now_s,
                        StopReason::VehicleFault {
                            code: code.code(),
                            name: code.name().to_string(),
                            detail,
                        },
                        AfterStop::Exit,
                    );
                }
            }
            Message::SetDrive(_) | Message::Stop { .. } | Message::Ping { .. } => {
                self.actions.push(Action::Warn(Warning::Unexpected {
                    message: format!("{} received from the vehicle side", message.name()),
                }));
            }
        }
    }

    fn handle_ack(&mut self, now_s: f64, seq: u16) {
        let Some(k) = self.outstanding.iter().position(|p| p.seq == seq) else {
            self.stats.acks_unmatched += 1;
            // A late ack of a Stop still confirms the stop.
            if self.stop_seqs.contains(&seq) {
                self.stop_confirmed(now_s);
            }
            return;
        };
        let pending = self.outstanding.remove(k).unwrap_or(Pending {
            seq,
            sent_s: now_s,
            message: Message::Ack { seq },
        });
        let latency = (now_s - pending.sent_s).max(0.0);
        self.stats.acks += 1;
        self.latency_sum_s += latency;
        self.stats.ack_latency_max_s = self.stats.ack_latency_max_s.max(latency);
        self.last_ack_s = now_s;
        self.unacked_since_last_ack = 0;
        match self.phase {
            Phase::Handshake { .. } if self.ping_seqs.contains(&seq) => self.enter_driving(now_s),
            Phase::Stopping { .. } if self.stop_seqs.contains(&seq) => self.stop_confirmed(now_s),
            _ => {}
        }
    }

    fn stop_confirmed(&mut self, now_s: f64) {
        let Phase::Stopping {
            reason,
            then,
            attempts,
            ..
        } = &self.phase
        else {
            return;
        };
        match then {
            AfterStop::Exit => {
                let (reason, attempts) = (reason.clone(), *attempts);
                self.finish(now_s, reason, true, attempts);
            }
            AfterStop::Resume if self.config.resume_after_reconnect => self.enter_driving(now_s),
            AfterStop::Resume => {
                let (reason, attempts) = (reason.clone(), *attempts);
                self.finish(now_s, reason, true, attempts);
            }
        }
    }

    /// The port failed; the caller dropped the transport.
    pub fn transport_lost(&mut self, now_s: f64, error: &str) {
        match &self.phase {
            Phase::Reconnecting { .. } | Phase::Done => return,
            Phase::Stopping {
                then: AfterStop::Exit,
                reason,
                attempts,
                ..
            } => {
                let (reason, attempts) = (reason.clone(), *attempts);
                self.stats.disconnects += 1;
                self.finish(now_s, reason, false, attempts);
                return;
            }
            _ => {}
        }
        self.stats.disconnects += 1;
        self.outstanding.clear();
        if self.config.reconnect_timeout_s <= 0.0 {
            self.finish(
                now_s,
                StopReason::PortLost {
                    after_s: 0.0,
                    error: error.to_string(),
                },
                false,
                0,
            );
            return;
        }
        self.phase = Phase::Reconnecting {
            lost_s: now_s,
            next_attempt_s: now_s + self.config.reconnect_initial_backoff_s,
            backoff_s: self.config.reconnect_initial_backoff_s,
            error: error.to_string(),
            awaiting_result: false,
        };
    }

    /// The port was reopened after [`Action::Reconnect`].
    pub fn reconnected(&mut self, now_s: f64) {
        let Phase::Reconnecting { lost_s, error, .. } = &self.phase else {
            return;
        };
        self.stats.reconnects += 1;
        let reason = StopReason::PortLost {
            after_s: now_s - lost_s,
            error: error.clone(),
        };
        // Make sure the vehicle is stopped before anything else, then resume.
        self.begin_stop(now_s, reason, AfterStop::Resume);
    }

    /// Reopening failed after [`Action::Reconnect`].
    pub fn reconnect_failed(&mut self, now_s: f64, error: &str) {
        let max = self.config.reconnect_max_backoff_s;
        if let Phase::Reconnecting {
            next_attempt_s,
            backoff_s,
            error: last,
            awaiting_result,
            ..
        } = &mut self.phase
        {
            *backoff_s = (*backoff_s * 2.0).min(max);
            *next_attempt_s = now_s + *backoff_s;
            *last = error.to_string();
            *awaiting_result = false;
            let retry_in_s = *backoff_s;
            self.actions.push(Action::Warn(Warning::ReconnectFailed {
                error: error.to_string(),
                retry_in_s,
            }));
        }
    }

    /// Advances the timers to `now_s` and returns what to do, in order.
    pub fn poll(&mut self, now_s: f64) -> Vec<Action> {
        self.expire_acks(now_s);
        match self.phase.clone() {
            Phase::Handshake {
                since_s,
                next_ping_s,
            } => {
                if now_s - since_s > self.config.handshake_timeout_s {
                    self.begin_stop(
                        now_s,
                        StopReason::VehicleNotResponding {
                            waited_s: now_s - since_s,
                        },
                        AfterStop::Exit,
                    );
                    self.poll_stopping(now_s);
                } else if now_s >= next_ping_s {
                    let seq = self.take_seq();
                    self.ping_seqs.push(seq);
                    self.send(now_s, Message::Ping { seq });
                    self.phase = Phase::Handshake {
                        since_s,
                        next_ping_s: now_s + self.config.keepalive_period_s.max(0.25),
                    };
                }
            }
            Phase::Driving { next_keepalive_s } => {
                let silent_s = now_s - self.last_ack_s;
                let pose_silent_s = now_s - self.last_pose_s;
                if silent_s > self.config.max_ack_silence_s {
                    self.begin_stop(
                        now_s,
                        StopReason::MissingAcks {
                            silent_s,
                            unacked: self.unacked_since_last_ack,
                        },
                        AfterStop::Exit,
                    );
                    self.poll_stopping(now_s);
                } else if self
                    .config
                    .pose_timeout_s
                    .is_some_and(|t| pose_silent_s > t)
                {
                    self.begin_stop(
                        now_s,
                        StopReason::PoseTimeout {
                            silent_s: pose_silent_s,
                        },
                        AfterStop::Exit,
                    );
                    self.poll_stopping(now_s);
                } else if self.setpoint_dirty || now_s >= next_keepalive_s {
                    let seq = self.take_seq();
                    let sp = self.setpoint;
                    match SetDrive::new(seq, sp.amplitude_v, sp.bias_v, sp.frequency_hz) {
                        Ok(cmd) => self.send(now_s, Message::SetDrive(cmd)),
                        // Unreachable for a setpoint that passed `set_setpoint`; stop safely
                        // rather than send anything else.
                        Err(e) => self.begin_stop(
                            now_s,
                            StopReason::Error {
                                message: e.to_string(),
                            },
                            AfterStop::Exit,
                        ),
                    }
                    self.setpoint_dirty = false;
                    if let Phase::Driving { .. } = self.phase {
                        self.phase = Phase::Driving {
                            next_keepalive_s: now_s + self.config.keepalive_period_s,
                        };
                    }
                }
            }
            Phase::Stopping { .. } => self.poll_stopping(now_s),
            Phase::Reconnecting {
                lost_s,
                next_attempt_s,
                error,
                awaiting_result,
                ..
            } => {
                let pose_silent_s = now_s - self.last_pose_s;
                if self
                    .config
                    .pose_timeout_s
                    .is_some_and(|t| pose_silent_s > t)
                {
                    // The tracker went silent while the port is down: nothing can be sent,
                    // the firmware watchdog holds the vehicle at 0 V; end the run now
                    // rather than resume driving blind after the reconnect.
                    self.finish(
                        now_s,
                        StopReason::PoseTimeout {
                            silent_s: pose_silent_s,
                        },
                        false,
                        0,
                    );
                } else if now_s - lost_s > self.config.reconnect_timeout_s {
                    self.finish(
                        now_s,
                        StopReason::PortLost {
                            after_s: now_s - lost_s,
                            error,
                        },
                        false,
                        0,
                    );
                } else if !awaiting_result && now_s >= next_attempt_s {
                    if let Phase::Reconnecting {
                        awaiting_result, ..
                    } = &mut self.phase
                    {
                        *awaiting_result = true;
                    }
                    self.actions.push(Action::Reconnect);
                }
            }
            Phase::Done => {}
        }
        std::mem::take(&mut self.actions)
    }

    fn poll_stopping(&mut self, now_s: f64) {
        let Phase::Stopping {
            reason,
            next_send_s,
            attempts,
            then,
        } = self.phase.clone()
        else {
            return;
        };
        if now_s < next_send_s {
            return;
        }
        if attempts >= self.config.stop_attempts {
            let reason = if then == AfterStop::Resume {
                // The port came back but the vehicle does not answer.
                StopReason::MissingAcks {
                    silent_s: now_s - self.last_ack_s,
                    unacked: self.unacked_since_last_ack,
                }
            } else {
                reason
            };
            self.finish(now_s, reason, false, attempts);
            return;
        }
        let seq = self.take_seq();
        self.stop_seqs.push(seq);
        self.send(now_s, Message::Stop { seq });
        self.phase = Phase::Stopping {
            reason,
            then,
            next_send_s: now_s + self.config.stop_retry_period_s,
            attempts: attempts + 1,
        };
    }

    fn begin_stop(&mut self, now_s: f64, reason: StopReason, then: AfterStop) {
        self.stop_seqs.clear();
        self.phase = Phase::Stopping {
            reason,
            then,
            next_send_s: now_s,
            attempts: 0,
        };
    }

    fn enter_driving(&mut self, now_s: f64) {
        self.phase = Phase::Driving {
            next_keepalive_s: now_s,
        };
        self.setpoint_dirty = true;
        self.last_ack_s = now_s;
        self.last_pose_s = now_s;
        self.unacked_since_last_ack = 0;
        self.stop_seqs.clear();
    }

    fn finish(&mut self, now_s: f64, reason: StopReason, stop_confirmed: bool, stop_attempts: u32) {
        self.phase = Phase::Done;
        self.outstanding.clear();
        self.actions.push(Action::Exit(Outcome {
            reason,
            t_s: now_s,
            stop_confirmed,
            stop_attempts,
        }));
    }

    fn take_seq(&mut self) -> u16 {
        let s = self.next_seq;
        self.next_seq = self.next_seq.wrapping_add(1);
        self.seqs_taken += 1;
        s
    }

    /// Whether `seq` is a number this run has sent (numbers start at 1 and count up), or
    /// 0, the firmware's "no command yet". Telemetry carrying another number was queued
    /// by an earlier run.
    pub fn is_own_seq(&self, seq: u16) -> bool {
        seq == 0 || self.seqs_taken >= u64::from(u16::MAX) || u64::from(seq) <= self.seqs_taken
    }

    fn send(&mut self, now_s: f64, message: Message) {
        if let Some(seq) = message.seq() {
            self.outstanding.push_back(Pending {
                seq,
                sent_s: now_s,
                message,
            });
        }
        self.stats.commands_sent += 1;
        self.unacked_since_last_ack += 1;
        self.actions.push(Action::Send(message));
    }

    fn expire_acks(&mut self, now_s: f64) {
        while let Some(p) = self.outstanding.front() {
            if now_s - p.sent_s <= self.config.ack_timeout_s {
                break;
            }
            let p = *p;
            self.outstanding.pop_front();
            self.stats.acks_missed += 1;
            self.actions.push(Action::Warn(Warning::AckMissed {
                seq: p.seq,
                command: p.message.name().to_string(),
            }));
        }
    }
}
