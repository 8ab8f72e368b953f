//! The supervisor's reactions to what arrives from outside: messages from the vehicle (acks
//! matched to their commands and timed, telemetry, faults; the firmware watchdog's fault is
//! a warning, any other fault stops the run) and the port lost, reopened or not reopened
//! (exponential backoff, Stop first after a reopening).

use super::{AfterStop, Pending, Phase, Supervisor};
use crate::protocol::{FaultCode, Message};
use crate::safety::supervisor::{Action, StopReason, Warning};

impl Supervisor {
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
}
