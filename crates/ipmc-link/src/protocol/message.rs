//! The messages of the ipmc vehicle protocol, version 1, and their byte layouts.
//!
//! Every message is `version (u8) | type (u8) | body`, multi-byte fields big endian; the
//! layouts are documented with examples in `docs/protocol.md`. Parsing is strict: the exact
//! length of each type, valid codes only, so a frame that passed the radio's checksum by
//! chance is still very unlikely to pass as a command.

use super::fixed::Waveform;
use crate::error::{hex, LinkError};

/// The protocol version this build speaks.
pub const PROTOCOL_VERSION: u8 = 1;

/// Message type bytes. PC-to-vehicle types have the high bit clear, vehicle-to-PC types set.
pub mod message_type {
    /// PC -> vehicle: drive the fin with a biased sine.
    pub const SET_DRIVE: u8 = 0x01;
    /// PC -> vehicle: 0 V now.
    pub const STOP: u8 = 0x02;
    /// PC -> vehicle: are you there?
    pub const PING: u8 = 0x03;
    /// Vehicle -> PC: command received and applied.
    pub const ACK: u8 = 0x81;
    /// Vehicle -> PC: periodic state.
    pub const TELEMETRY: u8 = 0x82;
    /// Vehicle -> PC: something went wrong.
    pub const FAULT: u8 = 0x83;
}

/// A drive command: the waveform to apply from now on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SetDrive {
    /// Sequence number, echoed in the [`Message::Ack`].
    pub seq: u16,
    /// The waveform, bounded to +/-5 V by its encoding.
    pub waveform: Waveform,
}

impl SetDrive {
    /// Encodes a drive command; fails if the values cannot be encoded (see [`Waveform::new`]).
    pub fn new(
        seq: u16,
        amplitude_v: f64,
        bias_v: f64,
        frequency_hz: f64,
    ) -> Result<Self, LinkError> {
        Ok(SetDrive {
            seq,
            waveform: Waveform::new(amplitude_v, bias_v, frequency_hz)?,
        })
    }

    /// Amplitude in volts.
    pub fn amplitude_v(&self) -> f64 {
        self.waveform.amplitude_v()
    }

    /// Bias in volts.
    pub fn bias_v(&self) -> f64 {
        self.waveform.bias_v()
    }

    /// Frequency in hertz.
    pub fn frequency_hz(&self) -> f64 {
        self.waveform.frequency_hz()
    }
}

/// What the vehicle's firmware is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum VehicleState {
    /// 0: output at 0 V after a Stop or at power-up.
    Stopped,
    /// 1: applying the last SetDrive.
    Driving,
    /// 2: output at 0 V because no valid command arrived within the watchdog time.
    WatchdogStopped,
    /// 3: output at 0 V because of a fault (low supply, over-current).
    Faulted,
}

impl VehicleState {
    /// The wire code.
    pub fn code(self) -> u8 {
        match self {
            VehicleState::Stopped => 0,
            VehicleState::Driving => 1,
            VehicleState::WatchdogStopped => 2,
            VehicleState::Faulted => 3,
        }
    }

    /// From the wire code.
    pub fn from_code(code: u8) -> Option<Self> {
        Some(match code {
            0 => VehicleState::Stopped,
            1 => VehicleState::Driving,
            2 => VehicleState::WatchdogStopped,
            3 => VehicleState::Faulted,
            _ => return None,
        })
    }

    /// A short name for logs.
    pub fn name(self) -> &'static str {
        match self {
            VehicleState::Stopped => "stopped",
            VehicleState::Driving => "driving",
            VehicleState::WatchdogStopped => "watchdog-stopped",
            VehicleState::Faulted => "faulted",
        }
    }
}

/// Periodic vehicle state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Telemetry {
    /// Sequence number of the command whose values are applied.
    pub seq: u16,
    /// Supply (battery) voltage in millivolts.
    pub supply_mv: u16,
    /// The waveform the firmware is generating now (all zero when stopped).
    pub applied: Waveform,
    /// Firmware state.
    pub state: VehicleState,
}

impl Telemetry {
    /// Supply voltage in volts.
    pub fn supply_v(&self) -> f64 {
        f64::from(self.supply_mv) / 1000.0
    }
}

/// Why the vehicle reports a fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaultCode {
    /// 1: no valid command within the watchdog time; output set to 0 V. `detail` = last seq.
    WatchdogTimeout,
    /// 2: supply below the firmware's threshold; output set to 0 V. `detail` = supply in mV.
    LowSupply,
    /// 3: a message the firmware could not parse or would not apply. `detail` = its type byte.
    BadCommand,
    /// 4: a message of another protocol version. `detail` = the firmware's version.
    UnsupportedVersion,
    /// 5: fin current above the driver's limit; output set to 0 V. `detail` = current in mA.
    Overcurrent,
    /// Any other code, kept for the log.
    Other(u8),
}

impl FaultCode {
    /// The wire code.
    pub fn code(self) -> u8 {
        match self {
            FaultCode::WatchdogTimeout => 1,
            FaultCode::LowSupply => 2,
            FaultCode::BadCommand => 3,
            FaultCode::UnsupportedVersion => 4,
            FaultCode::Overcurrent => 5,
            FaultCode::Other(c) => c,
        }
    }

    /// From the wire code.
    pub fn from_code(code: u8) -> Self {
        match code {
            1 => FaultCode::WatchdogTimeout,
            2 => FaultCode::LowSupply,
            3 => FaultCode::BadCommand,
            4 => FaultCode::UnsupportedVersion,
            5 => FaultCode::Overcurrent,
            c => FaultCode::Other(c),
        }
    }

    /// A short name for logs.
    pub fn name(self) -> &'static str {
        match self {
            FaultCode::WatchdogTimeout => "watchdog timeout",
            FaultCode::LowSupply => "low supply",
            FaultCode::BadCommand => "bad command",
            FaultCode::UnsupportedVersion => "unsupported protocol version",
            FaultCode::Overcurrent => "over-current",
            FaultCode::Other(_) => "unknown fault",
        }
    }
}

/// One message of the vehicle protocol, in either direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Message {
    /// PC -> vehicle (0x01): apply a waveform.
    SetDrive(SetDrive),
    /// PC -> vehicle (0x02): output 0 V now.
    Stop {
        /// Sequence number, echoed in the Ack.
        seq: u16,
    },
    /// PC -> vehicle (0x03): request an Ack, changing nothing.
    Ping {
        /// Sequence number, echoed in the Ack.
        seq: u16,
    },
    /// Vehicle -> PC (0x81): the command with this sequence number was applied.
    Ack {
        /// The acknowledged sequence number.
        seq: u16,
    },
    /// Vehicle -> PC (0x82): periodic state.
    Telemetry(Telemetry),
    /// Vehicle -> PC (0x83): a fault.
    Fault {
        /// What went wrong.
        code: FaultCode,
        /// Code-specific detail (see [`FaultCode`]).
        detail: u16,
    },
}

fn invalid(reason: impl Into<String>, bytes: &[u8]) -> LinkError {
    LinkError::Protocol {
        reason: reason.into(),
        payload_hex: hex(bytes),
    }
}

impl Message {
    /// The message type byte.
    pub fn type_byte(&self) -> u8 {
        use message_type::*;
        match self {
            Message::SetDrive(_) => SET_DRIVE,
            Message::Stop { .. } => STOP,
            Message::Ping { .. } => PING,
            Message::Ack { .. } => ACK,
            Message::Telemetry(_) => TELEMETRY,
            Message::Fault { .. } => FAULT,
        }
    }

    /// A short name for logs (`set_drive`, `stop`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            Message::SetDrive(_) => "set_drive",
            Message::Stop { .. } => "stop",
            Message::Ping { .. } => "ping",
            Message::Ack { .. } => "ack",
            Message::Telemetry(_) => "telemetry",
            Message::Fault { .. } => "fault",
        }
    }

    /// The sequence number, for the messages that carry one.
    pub fn seq(&self) -> Option<u16> {
        match self {
            Message::SetDrive(c) => Some(c.seq),
            Message::Stop { seq } | Message::Ping { seq } | Message::Ack { seq } => Some(*seq),
            Message::Telemetry(t) => Some(t.seq),
            Message::Fault { .. } => None,
        }
    }

    /// Whether the PC sends this message (a command) rather than the vehicle.
    pub fn is_command(&self) -> bool {
        self.type_byte() & 0x80 == 0
    }

    /// The wire bytes of the message.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = vec![PROTOCOL_VERSION, self.type_byte()];
        match self {
            Message::SetDrive(c) => {
                out.extend_from_slice(&c.seq.to_be_bytes());
                out.extend_from_slice(&c.waveform.high().raw().to_be_bytes());
                out.extend_from_slice(&c.waveform.low().raw().to_be_bytes());
                out.extend_from_slice(&c.waveform.frequency().raw().to_be_bytes());
            }
            Message::Stop { seq } | Message::Ping { seq } | Message::Ack { seq } => {
                out.extend_from_slice(&seq.to_be_bytes());
            }
            Message::Telemetry(t) => {
                out.extend_from_slice(&t.seq.to_be_bytes());
                out.extend_from_slice(&t.supply_mv.to_be_bytes());
                out.extend_from_slice(&t.applied.high().raw().to_be_bytes());
                out.extend_from_slice(&t.applied.low().raw().to_be_bytes());
                out.extend_from_slice(&t.applied.frequency().raw().to_be_bytes());
                out.push(t.state.code());
            }
            Message::Fault { code, detail } => {
                out.push(code.code());
                out.extend_from_slice(&detail.to_be_bytes());
            }
        }
        out
    }

    /// Parses the wire bytes of one message.
    pub fn parse(bytes: &[u8]) -> Result<Message, LinkError> {
        use message_type::*;
        if bytes.len() < 2 {
            return Err(invalid(
                format!("{} bytes is shorter than the 2-byte header", bytes.len()),
                bytes,
            ));
        }
        if bytes[0] != PROTOCOL_VERSION {
            return Err(LinkError::UnsupportedVersion {
                found: bytes[0],
                supported: PROTOCOL_VERSION,
            });
        }
        let ty = bytes[1];
        let body = &bytes[2..];
        let expected = match ty {
            SET_DRIVE => 8,
            STOP | PING | ACK => 2,
            TELEMETRY => 11,
            FAULT => 3,
            other => {
                return Err(invalid(
                    format!("unknown message type 0x{other:02X}"),
                    bytes,
                ))
            }
        };
        if body.len() != expected {
            return Err(invalid(
                format!(
                    "message type 0x{ty:02X} has a {expected}-byte body, found {}",
                    body.len()
                ),
                bytes,
            ));
        }
        let u16_at = |k: usize| u16::from_be_bytes([body[k], body[k + 1]]);
        let i16_at = |k: usize| i16::from_be_bytes([body[k], body[k + 1]]);
        let waveform_at = |k: usize| {
            Waveform::from_raw(i16_at(k), i16_at(k + 2), u16_at(k + 4)).ok_or_else(|| {
                invalid(
                    "waveform with low > high, a -32768 voltage code or a frequency above 20 Hz",
                    bytes,
                )
            })
        };
        Ok(match ty {
            SET_DRIVE => Message::SetDrive(SetDrive {
                seq: u16_at(0),
                waveform: waveform_at(2)?,
            }),
            STOP => Message::Stop { seq: u16_at(0) },
            PING => Message::Ping { seq: u16_at(0) },
            ACK => Message::Ack { seq: u16_at(0) },
            TELEMETRY => Message::Telemetry(Telemetry {
                seq: u16_at(0),
                supply_mv: u16_at(2),
                applied: waveform_at(4)?,
                state: VehicleState::from_code(body[10])
                    .ok_or_else(|| invalid(format!("unknown vehicle state {}", body[10]), bytes))?,
            }),
            _ => Message::Fault {
                code: FaultCode::from_code(body[0]),
                detail: u16_at(1),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn documented_examples() {
        // docs/protocol.md: SetDrive seq 7, 3.0 V amplitude, 0.5 V bias, 2 Hz.
        let m = Message::SetDrive(SetDrive::new(7, 3.0, 0.5, 2.0).unwrap());
        // high = 3.5 V -> round(3.5 * 32767 / 5) = 22937 = 0x5999,
        // low = -2.5 V -> -16384 (rounded from -16383.5) = 0xC000, 2000 mHz = 0x07D0.
        assert_eq!(
            m.to_bytes(),
            vec![0x01, 0x01, 0x00, 0x07, 0x59, 0x99, 0xC0, 0x00, 0x07, 0xD0]
        );
        assert_eq!(Message::parse(&m.to_bytes()).unwrap(), m);
        assert_eq!(
            Message::Stop { seq: 8 }.to_bytes(),
            vec![0x01, 0x02, 0x00, 0x08]
        );
        assert_eq!(
            Message::Ping { seq: 7 }.to_bytes(),
            vec![0x01, 0x03, 0x00, 0x07]
        );
        assert_eq!(
            Message::Ack { seq: 7 }.to_bytes(),
            vec![0x01, 0x81, 0x00, 0x07]
        );
        assert_eq!(
            Message::Fault {
                code: FaultCode::LowSupply,
                detail: 5900
            }
            .to_bytes(),
            vec![0x01, 0x83, 0x02, 0x17, 0x0C]
        );
    }

    #[test]
    fn strict_parsing() {
        assert!(matches!(
            Message::parse(&[0x02, 0x02, 0x00, 0x01]),
            Err(LinkError::UnsupportedVersion { found: 2, .. })
        ));
        assert!(Message::parse(&[0x01]).is_err());
        assert!(Message::parse(&[0x01, 0x02, 0x00]).is_err());
        assert!(Message::parse(&[0x01, 0x02, 0x00, 0x01, 0x00]).is_err());
        assert!(Message::parse(&[0x01, 0x44, 0x00, 0x01]).is_err());
        // low > high.
        assert!(
            Message::parse(&[0x01, 0x01, 0x00, 0x07, 0xC0, 0x00, 0x59, 0x99, 0x07, 0xD0]).is_err()
        );
        // -32768 voltage code.
        assert!(
            Message::parse(&[0x01, 0x01, 0x00, 0x07, 0x00, 0x00, 0x80, 0x00, 0x07, 0xD0]).is_err()
        );
        // 20.001 Hz.
        assert!(
            Message::parse(&[0x01, 0x01, 0x00, 0x07, 0x00, 0x00, 0x00, 0x00, 0x4E, 0x21]).is_err()
        );
    }

    #[test]
    fn directions() {
        assert!(Message::Ping { seq: 0 }.is_command());
        assert!(!Message::Ack { seq: 0 }.is_command());
    }
}
