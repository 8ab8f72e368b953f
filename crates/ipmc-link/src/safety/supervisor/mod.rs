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
//!
//! The module is split by concern: `config` holds the timing and safety parameters and their
//! checks, `outcome` the values the caller sees (actions, warnings, why a run ended,
//! counters), `events` the reactions to what arrives (messages from the vehicle, the port
//! lost or reopened), `timers` the clock-driven half (handshake pings, keepalives against the
//! firmware watchdog, ack and pose silence, Stop retries, reconnect backoff).

mod config;
mod events;
mod outcome;
mod timers;

use std::collections::VecDeque;

pub use config::SupervisorConfig;
pub use outcome::{Action, Outcome, PhaseName, StopReason, SupervisorStats, Warning};

use super::limits::Setpoint;
use crate::error::LinkError;
use crate::protocol::{Message, Telemetry};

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
}
