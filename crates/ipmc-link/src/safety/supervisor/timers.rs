//! The clock-driven half of the supervisor: handshake pings, setpoint keepalives (the
//! firmware's 1 s watchdog needs a steady stream), ack and pose silence limits, Stop retries
//! and reconnect attempts, all advanced by [`Supervisor::poll`] with the time passed in.

use super::{AfterStop, Pending, Phase, Supervisor};
use crate::protocol::{Message, SetDrive};
use crate::safety::supervisor::{Action, Outcome, StopReason, Warning};

impl Supervisor {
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

    pub(super) fn poll_stopping(&mut self, now_s: f64) {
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

    pub(super) fn begin_stop(&mut self, now_s: f64, reason: StopReason, then: AfterStop) {
        self.stop_seqs.clear();
        self.phase = Phase::Stopping {
            reason,
            then,
            next_send_s: now_s,
            attempts: 0,
        };
    }

    pub(super) fn enter_driving(&mut self, now_s: f64) {
        self.phase = Phase::Driving {
            next_keepalive_s: now_s,
        };
        self.setpoint_dirty = true;
        self.last_ack_s = now_s;
        self.last_pose_s = now_s;
        self.unacked_since_last_ack = 0;
        self.stop_seqs.clear();
    }

    pub(super) fn finish(
        &mut self,
        now_s: f64,
        reason: StopReason,
        stop_confirmed: bool,
        stop_attempts: u32,
    ) {
        self.phase = Phase::Done;
        self.outstanding.clear();
        self.actions.push(Action::Exit(Outcome {
            reason,
            t_s: now_s,
            stop_confirmed,
            stop_attempts,
        }));
    }

    pub(super) fn take_seq(&mut self) -> u16 {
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

    pub(super) fn send(&mut self, now_s: f64, message: Message) {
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
