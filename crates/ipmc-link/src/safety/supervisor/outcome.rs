//! What the supervisor tells its caller: the actions to carry out, the warnings to log, why
//! and how a run ended, its phase and its counters. Kept apart from the state machine because
//! the CLI, the log and the tests read these values without driving the machine.

use std::fmt;

use serde::Serialize;

use crate::protocol::Message;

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
    /// Try to reopen the port, then report with [`Supervisor::reconnected`](super::Supervisor::reconnected) or
    /// [`Supervisor::reconnect_failed`](super::Supervisor::reconnect_failed).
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
