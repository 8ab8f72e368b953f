//! Typed XBee API frames and their frame data (the bytes the length field counts).
//!
//! Layouts follow Digi's XBee/XBee-PRO 802.15.4 and Zigbee/DigiMesh user guides; all
//! multi-byte fields are big endian:
//!
//! | type | frame | frame data after the type byte |
//! |------|-------|--------------------------------|
//! | 0x08 | AT command | frame id, AT command (2 ASCII), parameter |
//! | 0x88 | AT command response | frame id, AT command (2), status, data |
//! | 0x00 | 802.15.4 TX request, 64-bit address | frame id, destination (8), options, RF data |
//! | 0x01 | 802.15.4 TX request, 16-bit address | frame id, destination (2), options, RF data |
//! | 0x80 | 802.15.4 RX packet, 64-bit address | source (8), RSSI, options, RF data |
//! | 0x81 | 802.15.4 RX packet, 16-bit address | source (2), RSSI, options, RF data |
//! | 0x89 | 802.15.4 TX status | frame id, status |
//! | 0x10 | Zigbee/DigiMesh transmit request | frame id, dest 64 (8), dest 16 (2), radius, options, RF data |
//! | 0x8B | Zigbee/DigiMesh transmit status | frame id, dest 16 (2), retries, delivery, discovery |
//! | 0x90 | Zigbee/DigiMesh receive packet | source 64 (8), source 16 (2), options, RF data |
//!
//! Any other frame type is kept as [`Frame::Unknown`] so that nothing the radio says is lost
//! from the log.

use crate::error::LinkError;

/// Frame type bytes.
pub mod frame_type {
    /// 802.15.4 transmit request with a 64-bit destination.
    pub const TX64: u8 = 0x00;
    /// 802.15.4 transmit request with a 16-bit destination.
    pub const TX16: u8 = 0x01;
    /// Local AT command.
    pub const AT_COMMAND: u8 = 0x08;
    /// Zigbee/DigiMesh transmit request.
    pub const TRANSMIT_REQUEST: u8 = 0x10;
    /// 802.15.4 receive packet with a 64-bit source.
    pub const RX64: u8 = 0x80;
    /// 802.15.4 receive packet with a 16-bit source.
    pub const RX16: u8 = 0x81;
    /// Local AT command response.
    pub const AT_RESPONSE: u8 = 0x88;
    /// 802.15.4 transmit status.
    pub const TX_STATUS: u8 = 0x89;
    /// Zigbee/DigiMesh transmit status.
    pub const TRANSMIT_STATUS: u8 = 0x8B;
    /// Zigbee/DigiMesh receive packet.
    pub const RECEIVE_PACKET: u8 = 0x90;
}

/// The 64-bit broadcast address.
pub const BROADCAST_64: u64 = 0x0000_0000_0000_FFFF;
/// The 64-bit address of a Zigbee network's coordinator.
pub const COORDINATOR_64: u64 = 0;
/// "16-bit address unknown" (Zigbee) or "use the 64-bit address" (802.15.4).
pub const UNKNOWN_16: u16 = 0xFFFE;

/// Local AT command (0x08): reads or sets one radio parameter.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AtCommand {
    /// Frame id echoed in the response; 0 asks for no response.
    pub frame_id: u8,
    /// Two ASCII characters, e.g. `*b"AP"`.
    pub command: [u8; 2],
    /// Parameter value; empty to query.
    pub parameter: Vec<u8>,
}

/// Local AT command response (0x88).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AtResponse {
    /// Frame id of the command answered.
    pub frame_id: u8,
    /// The command answered.
    pub command: [u8; 2],
    /// 0 OK, 1 error, 2 invalid command, 3 invalid parameter, 4 transmission failure.
    pub status: u8,
    /// The register value for a query.
    pub data: Vec<u8>,
}

/// 802.15.4 transmit request with a 64-bit destination (0x00).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Tx64Request {
    /// Frame id for the TX status; 0 disables it.
    pub frame_id: u8,
    /// Destination address; [`BROADCAST_64`] to broadcast.
    pub destination: u64,
    /// Options (0x01 disable ACK, 0x04 broadcast PAN id).
    pub options: u8,
    /// RF payload.
    pub data: Vec<u8>,
}

/// 802.15.4 transmit request with a 16-bit destination (0x01).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Tx16Request {
    /// Frame id for the TX status; 0 disables it.
    pub frame_id: u8,
    /// Destination `MY` address; 0xFFFF to broadcast.
    pub destination: u16,
    /// Options.
    pub options: u8,
    /// RF payload.
    pub data: Vec<u8>,
}

/// 802.15.4 receive packet with a 64-bit source (0x80).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rx64Packet {
    /// Sender's 64-bit address.
    pub source: u64,
    /// Received signal strength as `-dBm` (a value of 40 means -40 dBm).
    pub rssi_minus_dbm: u8,
    /// Options (0x02 address broadcast, 0x04 PAN broadcast).
    pub options: u8,
    /// RF payload.
    pub data: Vec<u8>,
}

/// 802.15.4 receive packet with a 16-bit source (0x81).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rx16Packet {
    /// Sender's `MY` address.
    pub source: u16,
    /// Received signal strength as `-dBm`.
    pub rssi_minus_dbm: u8,
    /// Options.
    pub options: u8,
    /// RF payload.
    pub data: Vec<u8>,
}

/// 802.15.4 transmit status (0x89).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TxStatus {
    /// Frame id of the request answered.
    pub frame_id: u8,
    /// 0 success, 1 no ACK, 2 CCA failure, 3 purged.
    pub status: u8,
}

/// Zigbee/DigiMesh transmit request (0x10).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TransmitRequest {
    /// Frame id for the transmit status; 0 disables it.
    pub frame_id: u8,
    /// 64-bit destination; [`COORDINATOR_64`] or [`BROADCAST_64`] are special.
    pub destination64: u64,
    /// 16-bit network address, [`UNKNOWN_16`] when unknown.
    pub destination16: u16,
    /// Maximum hops of a broadcast; 0 for the network maximum.
    pub broadcast_radius: u8,
    /// Transmit options.
    pub options: u8,
    /// RF payload.
    pub data: Vec<u8>,
}

/// Zigbee/DigiMesh transmit status (0x8B).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TransmitStatus {
    /// Frame id of the request answered.
    pub frame_id: u8,
    /// 16-bit address the packet was delivered to.
    pub destination16: u16,
    /// Number of application retries.
    pub retry_count: u8,
    /// Delivery status; 0 is success (see [`delivery_status_text`]).
    pub delivery_status: u8,
    /// Route/address discovery that was needed.
    pub discovery_status: u8,
}

/// Zigbee/DigiMesh receive packet (0x90).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReceivePacket {
    /// Sender's 64-bit address.
    pub source64: u64,
    /// Sender's 16-bit network address.
    pub source16: u16,
    /// Receive options (0x01 acknowledged, 0x02 broadcast).
    pub options: u8,
    /// RF payload.
    pub data: Vec<u8>,
}

/// One XBee API frame.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Frame {
    /// 0x08.
    AtCommand(AtCommand),
    /// 0x88.
    AtResponse(AtResponse),
    /// 0x00.
    Tx64(Tx64Request),
    /// 0x01.
    Tx16(Tx16Request),
    /// 0x80.
    Rx64(Rx64Packet),
    /// 0x81.
    Rx16(Rx16Packet),
    /// 0x89.
    TxStatus(TxStatus),
    /// 0x10.
    TransmitRequest(TransmitRequest),
    /// 0x8B.
    TransmitStatus(TransmitStatus),
    /// 0x90.
    ReceivePacket(ReceivePacket),
    /// Any other frame type, kept verbatim.
    Unknown {
        /// The frame type byte.
        frame_type: u8,
        /// The frame data after the type byte.
        data: Vec<u8>,
    },
}

/// A human-readable meaning of a Zigbee/DigiMesh delivery status byte (0x8B), for logs.
pub fn delivery_status_text(status: u8) -> &'static str {
    match status {
        0x00 => "success",
        0x01 => "MAC ACK failure",
        0x02 => "CCA/LBT failure",
        0x15 => "invalid destination endpoint",
        0x21 => "network ACK failure",
        0x22 => "not joined to network",
        0x23 => "self-addressed",
        0x24 => "address not found",
        0x25 => "route not found",
        0x26 => "broadcast relay not heard",
        0x2B => "invalid binding table index",
        0x2C => "resource error",
        0x32 => "resource error (no buffers)",
        0x74 => "payload too large",
        0x75 => "indirect message unrequested",
        _ => "unrecognised delivery status",
    }
}

/// A human-readable meaning of an 802.15.4 TX status byte (0x89), for logs.
pub fn tx_status_text(status: u8) -> &'static str {
    match status {
        0 => "success",
        1 => "no ACK received",
        2 => "CCA failure",
        3 => "purged",
        _ => "unrecognised TX status",
    }
}

impl Frame {
    /// The frame type byte.
    pub fn frame_type(&self) -> u8 {
        use frame_type::*;
        match self {
            Frame::AtCommand(_) => AT_COMMAND,
            Frame::AtResponse(_) => AT_RESPONSE,
            Frame::Tx64(_) => TX64,
            Frame::Tx16(_) => TX16,
            Frame::Rx64(_) => RX64,
            Frame::Rx16(_) => RX16,
            Frame::TxStatus(_) => TX_STATUS,
            Frame::TransmitRequest(_) => TRANSMIT_REQUEST,
            Frame::TransmitStatus(_) => TRANSMIT_STATUS,
            Frame::ReceivePacket(_) => RECEIVE_PACKET,
            Frame::Unknown { frame_type, .. } => *frame_type,
        }
    }

    /// The RF payload carried by a receive frame (0x80, 0x81, 0x90), if this is one.
    pub fn received_payload(&self) -> Option<&[u8]> {
        match self {
            Frame::Rx64(f) => Some(&f.data),
            Frame::Rx16(f) => Some(&f.data),
            Frame::ReceivePacket(f) => Some(&f.data),
            _ => None,
        }
    }

    /// The RF payload of a transmit request (0x00, 0x01, 0x10), if this is one.
    pub fn transmit_payload(&self) -> Option<&[u8]> {
        match self {
            Frame::Tx64(f) => Some(&f.data),
            Frame::Tx16(f) => Some(&f.data),
            Frame::TransmitRequest(f) => Some(&f.data),
            _ => None,
        }
    }

    /// The frame id of a transmit request, 0 for frames without one.
    pub fn frame_id(&self) -> u8 {
        match self {
            Frame::AtCommand(f) => f.frame_id,
            Frame::AtResponse(f) => f.frame_id,
            Frame::Tx64(f) => f.frame_id,
            Frame::Tx16(f) => f.frame_id,
            Frame::TxStatus(f) => f.frame_id,
            Frame::TransmitRequest(f) => f.frame_id,
            Frame::TransmitStatus(f) => f.frame_id,
            _ => 0,
        }
    }

    /// Appends the frame data (type byte first, unescaped, no checksum) to `out`.
    pub fn write_frame_data(&self, out: &mut Vec<u8>) {
        out.push(self.frame_type());
        match self {
            Frame::AtCommand(f) => {
                out.push(f.frame_id);
                out.extend_from_slice(&f.command);
                out.extend_from_slice(&f.parameter);
            }
            Frame::AtResponse(f) => {
                out.push(f.frame_id);
                out.extend_from_slice(&f.command);
                out.push(f.status);
                out.extend_from_slice(&f.data);
            }
            Frame::Tx64(f) => {
                out.push(f.frame_id);
                out.extend_from_slice(&f.destination.to_be_bytes());
                out.push(f.options);
                out.extend_from_slice(&f.data);
            }
            Frame::Tx16(f) => {
                out.push(f.frame_id);
                out.extend_from_slice(&f.destination.to_be_bytes());
                out.push(f.options);
                out.extend_from_slice(&f.data);
            }
            Frame::Rx64(f) => {
                out.extend_from_slice(&f.source.to_be_bytes());
                out.push(f.rssi_minus_dbm);
                out.push(f.options);
                out.extend_from_slice(&f.data);
            }
            Frame::Rx16(f) => {
                out.extend_from_slice(&f.source.to_be_bytes());
                out.push(f.rssi_minus_dbm);
                out.push(f.options);
                out.extend_from_slice(&f.data);
            }
            Frame::TxStatus(f) => {
                out.push(f.frame_id);
                out.push(f.status);
            }
            Frame::TransmitRequest(f) => {
                out.push(f.frame_id);
                out.extend_from_slice(&f.destination64.to_be_bytes());
                out.extend_from_slice(&f.destination16.to_be_bytes());
                out.push(f.broadcast_radius);
                out.push(f.options);
                out.extend_from_slice(&f.data);
            }
            Frame::TransmitStatus(f) => {
                out.push(f.frame_id);
                out.extend_from_slice(&f.destination16.to_be_bytes());
                out.push(f.retry_count);
                out.push(f.delivery_status);
                out.push(f.discovery_status);
            }
            Frame::ReceivePacket(f) => {
                out.extend_from_slice(&f.source64.to_be_bytes());
                out.extend_from_slice(&f.source16.to_be_bytes());
                out.push(f.options);
                out.extend_from_slice(&f.data);
            }
            Frame::Unknown { data, .. } => out.extend_from_slice(data),
        }
    }

    /// The frame data as a new vector.
    pub fn frame_data(&self) -> Vec<u8> {
        let mut out = Vec::new();
        self.write_frame_data(&mut out);
        out
    }

    /// Parses frame data (type byte first, unescaped, checksum already verified).
    pub fn parse(frame_data: &[u8]) -> Result<Frame, LinkError> {
        use frame_type::*;
        let Some((&ty, body)) = frame_data.split_first() else {
            return Err(LinkError::MalformedFrame {
                frame_type: 0,
                len: 0,
                reason: "empty frame data has no frame type byte",
            });
        };
        let short = |need: usize, what: &'static str| -> Result<(), LinkError> {
            if body.len() < need {
                Err(LinkError::MalformedFrame {
                    frame_type: ty,
                    len: frame_data.len(),
                    reason: what,
                })
            } else {
                Ok(())
            }
        };
        let frame = match ty {
            AT_COMMAND => {
                short(
                    3,
                    "an AT command needs a frame id and two command characters",
                )?;
                Frame::AtCommand(AtCommand {
                    frame_id: body[0],
                    command: [body[1], body[2]],
                    parameter: body[3..].to_vec(),
                })
            }
            AT_RESPONSE => {
                short(4, "an AT response needs frame id, command and status")?;
                Frame::AtResponse(AtResponse {
                    frame_id: body[0],
                    command: [body[1], body[2]],
                    status: body[3],
                    data: body[4..].to_vec(),
                })
            }
            TX64 => {
                short(
                    10,
                    "a TX64 request needs frame id, 8-byte address and options",
                )?;
                Frame::Tx64(Tx64Request {
                    frame_id: body[0],
                    destination: be_u64(&body[1..9]),
                    options: body[9],
                    data: body[10..].to_vec(),
                })
            }
            TX16 => {
                short(
                    4,
                    "a TX16 request needs frame id, 2-byte address and options",
                )?;
                Frame::Tx16(Tx16Request {
                    frame_id: body[0],
                    destination: be_u16(&body[1..3]),
                    options: body[3],
                    data: body[4..].to_vec(),
                })
            }
            RX64 => {
                short(
                    10,
                    "an RX64 packet needs an 8-byte source, RSSI and options",
                )?;
                Frame::Rx64(Rx64Packet {
                    source: be_u64(&body[0..8]),
                    rssi_minus_dbm: body[8],
                    options: body[9],
                    data: body[10..].to_vec(),
                })
            }
            RX16 => {
                short(4, "an RX16 packet needs a 2-byte source, RSSI and options")?;
                Frame::Rx16(Rx16Packet {
                    source: be_u16(&body[0..2]),
                    rssi_minus_dbm: body[2],
                    options: body[3],
                    data: body[4..].to_vec(),
                })
            }
            TX_STATUS => {
                short(2, "a TX status needs frame id and status")?;
                if body.len() != 2 {
                    return Err(LinkError::MalformedFrame {
                        frame_type: ty,
                        len: frame_data.len(),
                        reason: "a TX status has exactly 3 bytes of frame data",
                    });
                }
                Frame::TxStatus(TxStatus {
                    frame_id: body[0],
                    status: body[1],
                })
            }
            TRANSMIT_REQUEST => {
                short(
                    13,
                    "a transmit request needs frame id, 64- and 16-bit addresses, radius and options",
                )?;
                Frame::TransmitRequest(TransmitRequest {
                    frame_id: body[0],
                    destination64: be_u64(&body[1..9]),
                    destination16: be_u16(&body[9..11]),
                    broadcast_radius: body[11],
                    options: body[12],
                    data: body[13..].to_vec(),
                })
            }
            TRANSMIT_STATUS => {
                if body.len() != 6 {
                    return Err(LinkError::MalformedFrame {
                        frame_type: ty,
                        len: frame_data.len(),
                        reason: "a transmit status has exactly 7 bytes of frame data",
                    });
                }
                Frame::TransmitStatus(TransmitStatus {
                    frame_id: body[0],
                    destination16: be_u16(&body[1..3]),
                    retry_count: body[3],
                    delivery_status: body[4],
                    discovery_status: body[5],
                })
            }
            RECEIVE_PACKET => {
                short(
                    11,
                    "a receive packet needs 64- and 16-bit sources and options",
                )?;
                Frame::ReceivePacket(ReceivePacket {
                    source64: be_u64(&body[0..8]),
                    source16: be_u16(&body[8..10]),
                    options: body[10],
                    data: body[11..].to_vec(),
                })
            }
            other => Frame::Unknown {
                frame_type: other,
                data: body.to_vec(),
            },
        };
        Ok(frame)
    }
}

fn be_u64(b: &[u8]) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[..8]);
    u64::from_be_bytes(a)
}

fn be_u16(b: &[u8]) -> u16 {
    u16::from_be_bytes([b[0], b[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_frames_are_malformed_not_panics() {
        for ty in 0..=255u8 {
            for len in 0..14 {
                let mut data = vec![ty];
                data.extend(std::iter::repeat_n(0xAA, len));
                // Either a typed frame or a clear error; never a panic.
                if let Ok(f) = Frame::parse(&data) {
                    assert_eq!(f.frame_type(), ty);
                    assert_eq!(f.frame_data(), data);
                }
            }
        }
        assert!(Frame::parse(&[]).is_err());
    }

    #[test]
    fn delivery_texts() {
        assert_eq!(delivery_status_text(0), "success");
        assert_eq!(delivery_status_text(0x24), "address not found");
        assert_eq!(tx_status_text(1), "no ACK received");
    }
}
