//! From application payloads to wire bytes and back, for each way a radio can be set up.
//!
//! On the PC side with the radio in API mode, a payload leaves as a transmit request (0x10 for
//! Zigbee and DigiMesh radios, 0x00 TX64 or 0x01 TX16 for 802.15.4 radios) and arrives inside a
//! receive frame (0x90, 0x80 or 0x81, whichever the radio uses); the radio's transmit status
//! frames report whether the RF transmission was acknowledged. With the radio in transparent
//! mode the payload travels in the COBS/CRC framing of [`crate::transparent`].

use serde::Serialize;

use crate::error::LinkError;
use crate::transparent::{
    encode_transparent_into, TransparentDecoder, TransparentStats, DEFAULT_MAX_PAYLOAD_LEN,
};
use crate::xbee::{
    encode_frame_into, ApiMode, AtCommand, Decoder, DecoderStats, Frame, TransmitRequest,
    Tx16Request, Tx64Request, BROADCAST_64, DEFAULT_MAX_FRAME_DATA_LEN, UNKNOWN_16,
};

/// How the local radio is set up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum LinkMode {
    /// API frames (`AP = 1` or `AP = 2`).
    Api(ApiMode),
    /// Transparent mode (`AP = 0`) with the ipmc COBS/CRC framing.
    Transparent,
}

impl LinkMode {
    /// Parses the CLI spelling: `1`, `2` or `transparent`.
    pub fn parse_cli(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "1" => Some(LinkMode::Api(ApiMode::Unescaped)),
            "2" => Some(LinkMode::Api(ApiMode::Escaped)),
            "0" | "transparent" | "at" => Some(LinkMode::Transparent),
            _ => None,
        }
    }

    /// The CLI spelling.
    pub fn cli_name(self) -> &'static str {
        match self {
            LinkMode::Api(ApiMode::Unescaped) => "1",
            LinkMode::Api(ApiMode::Escaped) => "2",
            LinkMode::Transparent => "transparent",
        }
    }

    /// The radio's `AP` parameter for this mode.
    pub fn ap_parameter(self) -> u8 {
        match self {
            LinkMode::Api(m) => m.ap_parameter(),
            LinkMode::Transparent => 0,
        }
    }
}

/// The radio family, which decides the transmit frame type in API mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum RadioFamily {
    /// Zigbee or DigiMesh firmware (the seed's XBee PRO modules run Zigbee): 0x10 / 0x90.
    Zigbee,
    /// 802.15.4 ("Series 1") firmware: 0x00 or 0x01 / 0x80 or 0x81.
    Ieee802154,
}

impl RadioFamily {
    /// Parses the CLI spelling: `zigbee`, `digimesh` or `802.15.4`.
    pub fn parse_cli(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "zigbee" | "digimesh" | "zb" | "dm" => Some(RadioFamily::Zigbee),
            "802.15.4" | "802154" | "ieee802154" | "series1" | "s1" => {
                Some(RadioFamily::Ieee802154)
            }
            _ => None,
        }
    }
}

/// The whole link configuration of one end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinkConfig {
    /// API or transparent mode.
    pub mode: LinkMode,
    /// Radio family (API mode only).
    pub radio: RadioFamily,
    /// 64-bit destination of transmit requests. Default [`BROADCAST_64`]; use the vehicle
    /// radio's `SH`/`SL` for acknowledged unicast.
    pub destination64: u64,
    /// 16-bit destination: the Zigbee network address ([`UNKNOWN_16`] if unknown) or, on
    /// 802.15.4, the vehicle's `MY` address (TX16 is used when it is not `0xFFFE`).
    pub destination16: u16,
    /// Bound on API frame data length in bytes (default 512).
    pub max_frame_data_len: usize,
    /// Bound on transparent-mode payload length in bytes (default 256).
    pub max_payload_len: usize,
}

impl LinkConfig {
    /// A configuration with the defaults for `mode` and `radio`.
    pub fn new(mode: LinkMode, radio: RadioFamily) -> Self {
        LinkConfig {
            mode,
            radio,
            destination64: BROADCAST_64,
            destination16: UNKNOWN_16,
            max_frame_data_len: DEFAULT_MAX_FRAME_DATA_LEN,
            max_payload_len: DEFAULT_MAX_PAYLOAD_LEN,
        }
    }
}

/// Something the link delivered.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Inbound {
    /// An application payload from the remote end.
    Payload(Vec<u8>),
    /// The local radio's report on one of our transmissions (0x89 or 0x8B).
    Delivery {
        /// Frame id of the transmit request.
        frame_id: u8,
        /// Delivery status; 0 is success.
        status: u8,
        /// Whether the radio reported success.
        ok: bool,
    },
    /// Any other API frame (AT responses, modem status, ...).
    Frame(Frame),
}

/// Link counters for the log, cumulative since the codec was created.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct CodecStats {
    /// Payloads encoded for sending.
    pub payloads_out: u64,
    /// Wire bytes produced.
    pub bytes_out: u64,
    /// Payloads received.
    pub payloads_in: u64,
    /// Delivery reports from the local radio that were failures.
    pub delivery_failures: u64,
    /// Delivery reports that were successes.
    pub delivery_ok: u64,
    /// API decoder counters (API mode).
    pub api: DecoderStats,
    /// Transparent decoder counters (transparent mode).
    pub transparent: TransparentStats,
}

impl CodecStats {
    /// Bytes the decoders dropped.
    pub fn bytes_discarded(&self) -> u64 {
        self.api.bytes_discarded + self.transparent.bytes_discarded
    }

    /// Frames or blocks the decoders rejected.
    pub fn frames_rejected(&self) -> u64 {
        self.api.rejected() + self.transparent.rejected()
    }

    /// Wire bytes received.
    pub fn bytes_in(&self) -> u64 {
        self.api.bytes_in + self.transparent.bytes_in
    }
}

/// Encoder and decoder of application payloads for one [`LinkConfig`].
#[derive(Debug, Clone)]
pub struct PayloadCodec {
    config: LinkConfig,
    api: Decoder,
    transparent: TransparentDecoder,
    next_frame_id: u8,
    stats: CodecStats,
}

impl PayloadCodec {
    /// A codec for `config`.
    pub fn new(config: LinkConfig) -> Self {
        let api_mode = match config.mode {
            LinkMode::Api(m) => m,
            LinkMode::Transparent => ApiMode::Escaped,
        };
        PayloadCodec {
            config,
            api: Decoder::with_max_len(api_mode, config.max_frame_data_len),
            transparent: TransparentDecoder::new(config.max_payload_len),
            next_frame_id: 1,
            stats: CodecStats::default(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &LinkConfig {
        &self.config
    }

    /// Counters.
    pub fn stats(&self) -> CodecStats {
        let mut s = self.stats;
        s.api = self.api.stats();
        s.transparent = self.transparent.stats();
        s
    }

    /// Frame ids cycle through 1 ..= 255; 0 would ask the radio for no status.
    fn take_frame_id(&mut self) -> u8 {
        let id = self.next_frame_id;
        self.next_frame_id = if id == 255 { 1 } else { id + 1 };
        id
    }

    /// Wire bytes carrying `payload` to the remote end, and the frame id whose delivery report
    /// to expect (API mode).
    pub fn encode_payload(&mut self, payload: &[u8]) -> Result<(Vec<u8>, Option<u8>), LinkError> {
        let mut out = Vec::new();
        let frame_id = match self.config.mode {
            LinkMode::Transparent => {
                encode_transparent_into(payload, self.config.max_payload_len, &mut out)?;
                None
            }
            LinkMode::Api(mode) => {
                let id = self.take_frame_id();
                let frame = match self.config.radio {
                    RadioFamily::Zigbee => Frame::TransmitRequest(TransmitRequest {
                        frame_id: id,
                        destination64: self.config.destination64,
                        destination16: self.config.destination16,
                        broadcast_radius: 0,
                        options: 0,
                        data: payload.to_vec(),
                    }),
                    RadioFamily::Ieee802154 if self.config.destination16 != UNKNOWN_16 => {
                        Frame::Tx16(Tx16Request {
                            frame_id: id,
                            destination: self.config.destination16,
                            options: 0,
                            data: payload.to_vec(),
                        })
                    }
                    RadioFamily::Ieee802154 => Frame::Tx64(Tx64Request {
                        frame_id: id,
                        destination: self.config.destination64,
                        options: 0,
                        data: payload.to_vec(),
                    }),
                };
                let len = frame.frame_data().len();
                if len > self.config.max_frame_data_len {
                    return Err(LinkError::FrameTooLong {
                        len,
                        max: self.config.max_frame_data_len,
                    });
                }
                encode_frame_into(&frame, mode, &mut out)?;
                Some(id)
            }
        };
        self.stats.payloads_out += 1;
        self.stats.bytes_out += out.len() as u64;
        Ok((out, frame_id))
    }

    /// Wire bytes of a local AT command (API mode only; `None` in transparent mode).
    pub fn encode_at_command(
        &mut self,
        command: [u8; 2],
        parameter: &[u8],
    ) -> Option<(Vec<u8>, u8)> {
        let LinkMode::Api(mode) = self.config.mode else {
            return None;
        };
        let id = self.take_frame_id();
        let frame = Frame::AtCommand(AtCommand {
            frame_id: id,
            command,
            parameter: parameter.to_vec(),
        });
        let mut out = Vec::new();
        encode_frame_into(&frame, mode, &mut out).ok()?;
        self.stats.bytes_out += out.len() as u64;
        Some((out, id))
    }

    /// Feeds received bytes; returns what they complete.
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Inbound> {
        let mut out = Vec::new();
        match self.config.mode {
            LinkMode::Transparent => {
                for p in self.transparent.feed(bytes) {
                    self.stats.payloads_in += 1;
                    out.push(Inbound::Payload(p));
                }
            }
            LinkMode::Api(_) => {
                let frames = self.api.feed(bytes);
                self.classify(frames, &mut out);
            }
        }
        out
    }

    /// Bytes of a partial frame held by the decoder.
    pub fn buffered(&self) -> usize {
        match self.config.mode {
            LinkMode::Transparent => self.transparent.buffered(),
            LinkMode::Api(_) => self.api.buffered(),
        }
    }

    /// Abandons a partial frame after a quiet spell on the line and returns what rescanning
    /// its bytes recovered (see [`Decoder::flush_partial`]).
    pub fn flush_partial(&mut self) -> Vec<Inbound> {
        let mut out = Vec::new();
        match self.config.mode {
            LinkMode::Transparent => self.transparent.flush_partial(),
            LinkMode::Api(_) => {
                let frames = self.api.flush_partial();
                self.classify(frames, &mut out);
            }
        }
        out
    }

    fn classify(&mut self, frames: Vec<Frame>, out: &mut Vec<Inbound>) {
        for frame in frames {
            let item = match frame {
                Frame::ReceivePacket(f) => Inbound::Payload(f.data),
                Frame::Rx64(f) => Inbound::Payload(f.data),
                Frame::Rx16(f) => Inbound::Payload(f.data),
                Frame::TransmitStatus(s) => Inbound::Delivery {
                    frame_id: s.frame_id,
                    status: s.delivery_status,
                    ok: s.delivery_status == 0,
                },
                Frame::TxStatus(s) => Inbound::Delivery {
                    frame_id: s.frame_id,
                    status: s.status,
                    ok: s.status == 0,
                },
                other => Inbound::Frame(other),
            };
            match &item {
                Inbound::Payload(_) => self.stats.payloads_in += 1,
                Inbound::Delivery { ok: true, .. } => self.stats.delivery_ok += 1,
                Inbound::Delivery { ok: false, .. } => self.stats.delivery_failures += 1,
                Inbound::Frame(_) => {}
            }
            out.push(item);
        }
    }

    /// Drops partial frames (after a reconnect).
    pub fn reset_decoder(&mut self) {
        self.api.reset();
        self.transparent.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::xbee::{encode_frame, ReceivePacket, TransmitStatus};

    #[test]
    fn api_payload_goes_out_as_transmit_request() {
        let mut c = PayloadCodec::new(LinkConfig::new(
            LinkMode::Api(ApiMode::Escaped),
            RadioFamily::Zigbee,
        ));
        let (wire, id) = c.encode_payload(&[0x01, 0x03, 0x00, 0x07]).unwrap();
        assert_eq!(id, Some(1));
        let mut d = Decoder::new(ApiMode::Escaped);
        let frames = d.feed(&wire);
        assert_eq!(frames.len(), 1);
        assert_eq!(
            frames[0].transmit_payload(),
            Some(&[0x01, 0x03, 0x00, 0x07][..])
        );
    }

    #[test]
    fn receive_and_status_frames_are_classified() {
        let mut c = PayloadCodec::new(LinkConfig::new(
            LinkMode::Api(ApiMode::Unescaped),
            RadioFamily::Zigbee,
        ));
        let mut wire = encode_frame(
            &Frame::ReceivePacket(ReceivePacket {
                source64: 0x0013A200_40A1B2C3,
                source16: 0x1234,
                options: 1,
                data: vec![1, 0x81, 0, 7],
            }),
            ApiMode::Unescaped,
        )
        .unwrap();
        wire.extend(
            encode_frame(
                &Frame::TransmitStatus(TransmitStatus {
                    frame_id: 1,
                    destination16: 0x1234,
                    retry_count: 0,
                    delivery_status: 0x21,
                    discovery_status: 0,
                }),
                ApiMode::Unescaped,
            )
            .unwrap(),
        );
        let got = c.feed(&wire);
        assert_eq!(
            got,
            vec![
                Inbound::Payload(vec![1, 0x81, 0, 7]),
                Inbound::Delivery {
                    frame_id: 1,
                    status: 0x21,
                    ok: false
                }
            ]
        );
        assert_eq!(c.stats().delivery_failures, 1);
    }

    #[test]
    fn frame_ids_skip_zero() {
        let mut c = PayloadCodec::new(LinkConfig::new(
            LinkMode::Api(ApiMode::Escaped),
            RadioFamily::Ieee802154,
        ));
        let mut seen = Vec::new();
        for _ in 0..300 {
            seen.push(c.encode_payload(&[1]).unwrap().1.unwrap());
        }
        assert!(!seen.contains(&0));
        assert_eq!(seen[254], 255);
        assert_eq!(seen[255], 1);
    }

    #[test]
    fn cli_spellings() {
        assert_eq!(
            LinkMode::parse_cli("2"),
            Some(LinkMode::Api(ApiMode::Escaped))
        );
        assert_eq!(
            LinkMode::parse_cli("transparent"),
            Some(LinkMode::Transparent)
        );
        assert_eq!(LinkMode::parse_cli("3"), None);
        assert_eq!(
            RadioFamily::parse_cli("802.15.4"),
            Some(RadioFamily::Ieee802154)
        );
    }
}
