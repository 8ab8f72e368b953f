//! The drive loop's link session: transport, codec and supervisor glued together.
//!
//! [`Session::step`] does one turn of the loop at the time it is given: it reads what the
//! transport has (waiting at most the transport's read timeout), decodes frames and messages,
//! feeds them to the [`Supervisor`], and carries out the supervisor's actions (send, reopen the
//! port, exit). Everything that happened comes back as [`SessionEvent`]s for the caller to log.
//! The session does no other I/O and reads no clock, so tests drive it with a fake transport
//! and a manual clock.

use serde::Serialize;

use crate::codec::{CodecStats, Inbound, LinkConfig, PayloadCodec};
use crate::error::LinkError;
use crate::protocol::Message;
use crate::safety::{
    Action, Outcome, PhaseName, Setpoint, StopReason, Supervisor, SupervisorConfig,
    SupervisorStats, Warning,
};
use crate::transport::{Connector, Transport};
use crate::xbee::Frame;

/// Something that happened during a [`Session::step`].
#[derive(Debug, Clone, PartialEq)]
pub enum SessionEvent {
    /// A message went out.
    Sent {
        /// The message.
        message: Message,
        /// Its size on the wire, bytes.
        wire_bytes: usize,
        /// The XBee frame id whose delivery report to expect.
        frame_id: Option<u8>,
    },
    /// A message came in.
    Received {
        /// The message.
        message: Message,
    },
    /// The local radio reported on a transmission.
    Delivery {
        /// Frame id of the transmission.
        frame_id: u8,
        /// Status byte; 0 is success.
        status: u8,
        /// Whether it was delivered.
        ok: bool,
    },
    /// Another radio frame (an AT response, a modem status).
    RadioFrame {
        /// The frame.
        frame: Frame,
    },
    /// A payload that is not a protocol message.
    Undecodable {
        /// Why.
        error: String,
    },
    /// A write failed without the port disappearing (flow control, a full buffer).
    SendFailed {
        /// The message that was not sent.
        message: Message,
        /// Why.
        error: String,
    },
    /// The port disappeared.
    LinkLost {
        /// Why.
        error: String,
    },
    /// The port was reopened.
    LinkRestored,
    /// A warning of the supervisor.
    Warning(Warning),
    /// The run is over.
    Finished(Outcome),
}

impl SessionEvent {
    /// A stable short name for logs.
    pub fn kind(&self) -> &'static str {
        match self {
            SessionEvent::Sent { .. } => "sent",
            SessionEvent::Received { .. } => "received",
            SessionEvent::Delivery { .. } => "delivery",
            SessionEvent::RadioFrame { .. } => "radio_frame",
            SessionEvent::Undecodable { .. } => "undecodable",
            SessionEvent::SendFailed { .. } => "send_failed",
            SessionEvent::LinkLost { .. } => "link_lost",
            SessionEvent::LinkRestored => "link_restored",
            SessionEvent::Warning(_) => "warning",
            SessionEvent::Finished(_) => "finished",
        }
    }
}

/// All link statistics, for the log.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct LinkStats {
    /// Framing and decoder counters.
    pub codec: CodecStats,
    /// Supervisor counters (acks, latency, reconnects).
    pub supervisor: SupervisorStats,
    /// Payloads that were not protocol messages.
    pub undecodable_payloads: u64,
    /// Writes that failed without a disconnect.
    pub send_failures: u64,
    /// Bytes that were waiting in the port when it was opened (or reopened) and were
    /// discarded unread: frames from before this run.
    pub stale_bytes_discarded: u64,
    /// Telemetry frames ignored because their sequence number is not one this run sent
    /// (an earlier run's frames still in flight).
    pub stale_telemetry: u64,
}

/// Transport, codec and supervisor of one drive run.
pub struct Session<C: Connector> {
    connector: C,
    transport: Option<C::Transport>,
    codec: PayloadCodec,
    supervisor: Supervisor,
    read_buf: Vec<u8>,
    undecodable_payloads: u64,
    send_failures: u64,
    stale_bytes_discarded: u64,
    stale_telemetry: u64,
    /// When the last byte arrived, s.
    last_rx_s: f64,
    finished: bool,
}

/// A partial frame older than this with no byte since is abandoned and rescanned, s. At 9600
/// baud a byte takes about 1 ms and radios send frames back to back; USB serial adapters add
/// up to 16 ms of latency, so 100 ms of silence inside a frame means the frame is broken.
pub const INTER_BYTE_TIMEOUT_S: f64 = 0.1;

impl<C: Connector> std::fmt::Debug for Session<C> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("port", &self.connector.name())
            .field("phase", &self.supervisor.phase())
            .finish()
    }
}

impl<C: Connector> Session<C> {
    /// A session on an already opened `transport`, starting its handshake at `now_s`. The
    /// bytes waiting in the transport are discarded first: they were sent before this run.
    pub fn new(
        connector: C,
        mut transport: C::Transport,
        link: LinkConfig,
        config: SupervisorConfig,
        now_s: f64,
    ) -> Result<Self, LinkError> {
        let stale = transport.discard_input()?;
        Ok(Session {
            connector,
            transport: Some(transport),
            codec: PayloadCodec::new(link),
            supervisor: Supervisor::new(config, now_s)?,
            read_buf: vec![0; 1024],
            undecodable_payloads: 0,
            send_failures: 0,
            stale_bytes_discarded: stale as u64,
            stale_telemetry: 0,
            last_rx_s: now_s,
            finished: false,
        })
    }

    /// The link configuration.
    pub fn link_config(&self) -> &LinkConfig {
        self.codec.config()
    }

    /// The supervisor (phase, setpoint, last telemetry).
    pub fn supervisor(&self) -> &Supervisor {
        &self.supervisor
    }

    /// The current phase.
    pub fn phase(&self) -> PhaseName {
        self.supervisor.phase()
    }

    /// Whether the run is over.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// Sets a setpoint after checking the limits; see [`Supervisor::set_setpoint`].
    pub fn set_setpoint(&mut self, setpoint: Setpoint) -> Result<(), LinkError> {
        self.supervisor.set_setpoint(setpoint)
    }

    /// Sets a controller's setpoint, saturated to the limits; returns what is in force.
    pub fn set_setpoint_clamped(&mut self, setpoint: Setpoint) -> Setpoint {
        self.supervisor.set_setpoint_clamped(setpoint)
    }

    /// A pose arrived.
    pub fn pose_received(&mut self, now_s: f64) {
        self.supervisor.pose_received(now_s);
    }

    /// Ends the run with `reason` (Stop is sent first).
    pub fn request_stop(&mut self, now_s: f64, reason: StopReason) {
        self.supervisor.request_stop(now_s, reason);
    }

    /// Sends a local AT command to the radio (API mode); the response arrives as a
    /// [`SessionEvent::RadioFrame`]. Returns the frame id.
    pub fn query_radio(&mut self, command: [u8; 2]) -> Option<u8> {
        let (wire, id) = self.codec.encode_at_command(command, &[])?;
        let t = self.transport.as_mut()?;
        t.write_all(&wire).ok()?;
        Some(id)
    }

    /// All counters.
    pub fn stats(&self) -> LinkStats {
        LinkStats {
            codec: self.codec.stats(),
            supervisor: self.supervisor.stats(),
            undecodable_payloads: self.undecodable_payloads,
            send_failures: self.send_failures,
            stale_bytes_discarded: self.stale_bytes_discarded,
            stale_telemetry: self.stale_telemetry,
        }
    }

    fn lose_transport(&mut self, now_s: f64, error: &LinkError, events: &mut Vec<SessionEvent>) {
        self.transport = None;
        self.codec.reset_decoder();
        let text = error.to_string();
        self.supervisor.transport_lost(now_s, &text);
        events.push(SessionEvent::LinkLost { error: text });
    }

    fn read_inbound(&mut self, now_s: f64, events: &mut Vec<SessionEvent>) {
        // Read until the transport has nothing more, but at most a few buffers per step so a
        // babbling port cannot starve the timers.
        for _ in 0..8 {
            let Some(t) = self.transport.as_mut() else {
                return;
            };
            let n = match t.read(&mut self.read_buf) {
                Ok(n) => n,
                Err(e) => {
                    self.lose_transport(now_s, &e, events);
                    return;
                }
            };
            if n == 0 {
                if self.codec.buffered() > 0 && now_s - self.last_rx_s > INTER_BYTE_TIMEOUT_S {
                    let recovered = self.codec.flush_partial();
                    self.deliver(now_s, recovered, events);
                }
                return;
            }
            self.last_rx_s = now_s;
            let inbound = self.codec.feed(&self.read_buf[..n]);
            self.deliver(now_s, inbound, events);
            if n < self.read_buf.len() {
                return;
            }
        }
    }

    fn deliver(&mut self, now_s: f64, inbound: Vec<Inbound>, events: &mut Vec<SessionEvent>) {
        for item in inbound {
            match item {
                Inbound::Payload(p) => match Message::parse(&p) {
                    Ok(Message::Telemetry(t)) if !self.supervisor.is_own_seq(t.seq) => {
                        // An earlier run's frame (its last command's number): not the
                        // state of this run's vehicle.
                        self.stale_telemetry += 1;
                    }
                    Ok(message) => {
                        self.supervisor.handle_message(now_s, &message);
                        events.push(SessionEvent::Received { message });
                    }
                    Err(e) => {
                        self.undecodable_payloads += 1;
                        events.push(SessionEvent::Undecodable {
                            error: e.to_string(),
                        });
                    }
                },
                Inbound::Delivery {
                    frame_id,
                    status,
                    ok,
                } => events.push(SessionEvent::Delivery {
                    frame_id,
                    status,
                    ok,
                }),
                Inbound::Frame(frame) => events.push(SessionEvent::RadioFrame { frame }),
            }
        }
    }

    fn send(&mut self, now_s: f64, message: Message, events: &mut Vec<SessionEvent>) {
        let (wire, frame_id) = match self.codec.encode_payload(&message.to_bytes()) {
            Ok(x) => x,
            Err(e) => {
                self.send_failures += 1;
                events.push(SessionEvent::SendFailed {
                    message,
                    error: e.to_string(),
                });
                return;
            }
        };
        let Some(t) = self.transport.as_mut() else {
            self.send_failures += 1;
            events.push(SessionEvent::SendFailed {
                message,
                error: "no transport".into(),
            });
            return;
        };
        match t.write_all(&wire) {
            Ok(()) => events.push(SessionEvent::Sent {
                message,
                wire_bytes: wire.len(),
                frame_id,
            }),
            Err(e) if e.is_disconnect() => {
                events.push(SessionEvent::SendFailed {
                    message,
                    error: e.to_string(),
                });
                self.send_failures += 1;
                self.lose_transport(now_s, &e, events);
            }
            Err(e) => {
                self.send_failures += 1;
                events.push(SessionEvent::SendFailed {
                    message,
                    error: e.to_string(),
                });
            }
        }
    }

    /// One turn of the drive loop at `now_s`.
    pub fn step(&mut self, now_s: f64) -> Vec<SessionEvent> {
        let mut events = Vec::new();
        if self.finished {
            return events;
        }
        self.read_inbound(now_s, &mut events);
        // A reconnect or a lost port changes the phase, which may have more to do at once
        // (send the resynchronising Stop, give up); a few rounds settle it.
        for _ in 0..4 {
            let actions = self.supervisor.poll(now_s);
            if actions.is_empty() {
                break;
            }
            for action in actions {
                match action {
                    Action::Send(m) => self.send(now_s, m, &mut events),
                    Action::Warn(w) => events.push(SessionEvent::Warning(w)),
                    Action::Reconnect => match self.connector.connect() {
                        Ok(mut t) => {
                            // What waited in the reopened port predates the reconnect.
                            if let Ok(n) = t.discard_input() {
                                self.stale_bytes_discarded += n as u64;
                            }
                            self.transport = Some(t);
                            self.codec.reset_decoder();
                            self.supervisor.reconnected(now_s);
                            events.push(SessionEvent::LinkRestored);
                        }
                        Err(e) => self.supervisor.reconnect_failed(now_s, &e.to_string()),
                    },
                    Action::Exit(outcome) => {
                        self.finished = true;
                        events.push(SessionEvent::Finished(outcome));
                    }
                }
            }
            if self.finished {
                break;
            }
        }
        events
    }
}
