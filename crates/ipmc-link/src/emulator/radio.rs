//! The radios between the PC and the vehicle, emulated as one box.
//!
//! On the PC's serial port an emulator must behave like the PC's local XBee: it answers
//! transmit requests with a transmit status, answers local AT commands, and delivers what the
//! vehicle sends inside receive frames. Behind it the air and the vehicle's radio, which hands
//! the bare payload to the microcontroller, are lossless here; faults are injected on the
//! serial side instead (see [`crate::transport::FaultyTransport`]).

use crate::codec::{LinkConfig, LinkMode, RadioFamily};
use crate::transparent::{encode_transparent_into, TransparentDecoder, TransparentStats};
use crate::xbee::{
    encode_frame_into, ApiMode, AtResponse, Decoder, DecoderStats, Frame, ReceivePacket,
    Rx16Packet, Rx64Packet, TransmitStatus, Tx16Request, Tx64Request, TxStatus,
};

/// Identity of the emulated vehicle radio.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RadioIdentity {
    /// 64-bit address (`SH`, `SL`) of the vehicle radio.
    pub address64: u64,
    /// 16-bit address (`MY`) of the vehicle radio.
    pub address16: u16,
    /// 64-bit address of the PC's radio.
    pub local_address64: u64,
    /// Node identifier string (`NI`) of the PC's radio.
    pub node_identifier: String,
    /// Firmware version (`VR`).
    pub firmware_version: u16,
}

impl Default for RadioIdentity {
    fn default() -> Self {
        RadioIdentity {
            address64: 0x0013_A200_4151_0C0E,
            address16: 0x0001,
            local_address64: 0x0013_A200_4151_0001,
            node_identifier: "IPMC-EMULATOR".to_string(),
            firmware_version: 0x2110,
        }
    }
}

/// What one chunk of bytes from the PC produced.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BridgeOutput {
    /// Payloads delivered to the vehicle's microcontroller.
    pub to_vehicle: Vec<Vec<u8>>,
    /// Bytes the PC's radio answers on the serial port (transmit statuses, AT responses).
    pub to_pc: Vec<u8>,
}

/// The emulated radio pair.
#[derive(Debug, Clone)]
pub struct RadioBridge {
    config: LinkConfig,
    identity: RadioIdentity,
    api: Decoder,
    transparent: TransparentDecoder,
}

impl RadioBridge {
    /// A bridge speaking `config` on the PC side.
    pub fn new(config: LinkConfig, identity: RadioIdentity) -> Self {
        let mode = match config.mode {
            LinkMode::Api(m) => m,
            LinkMode::Transparent => ApiMode::Escaped,
        };
        RadioBridge {
            config,
            identity,
            api: Decoder::with_max_len(mode, config.max_frame_data_len),
            transparent: TransparentDecoder::new(config.max_payload_len),
        }
    }

    /// Decoder counters of the PC-to-vehicle direction.
    pub fn stats(&self) -> (DecoderStats, TransparentStats) {
        (self.api.stats(), self.transparent.stats())
    }

    fn push_frame(&self, frame: &Frame, out: &mut Vec<u8>) {
        if let LinkMode::Api(mode) = self.config.mode {
            // Frames built here are always far below the length bound.
            let _ = encode_frame_into(frame, mode, out);
        }
    }

    fn at_response(&self, frame_id: u8, command: [u8; 2], parameter: &[u8]) -> AtResponse {
        let mut data = Vec::new();
        let mut status = 0;
        if parameter.is_empty() {
            match &command {
                b"AP" => data.push(self.config.mode.ap_parameter()),
                b"NI" => data.extend_from_slice(self.identity.node_identifier.as_bytes()),
                b"SH" => data.extend_from_slice(
                    &((self.identity.local_address64 >> 32) as u32).to_be_bytes(),
                ),
                b"SL" => {
                    data.extend_from_slice(&(self.identity.local_address64 as u32).to_be_bytes())
                }
                b"MY" => data.extend_from_slice(&0u16.to_be_bytes()),
                b"VR" => data.extend_from_slice(&self.identity.firmware_version.to_be_bytes()),
                b"BD" => data.push(3),
                b"CH" => data.push(0x0C),
                b"ID" => data.extend_from_slice(&0x3332u16.to_be_bytes()),
                b"DB" => data.push(40),
                _ => status = 2,
            }
        }
        AtResponse {
            frame_id,
            command,
            status,
            data,
        }
    }

    /// Handles bytes the PC wrote to its radio.
    pub fn from_pc(&mut self, bytes: &[u8]) -> BridgeOutput {
        let mut out = BridgeOutput::default();
        match self.config.mode {
            LinkMode::Transparent => out.to_vehicle = self.transparent.feed(bytes),
            LinkMode::Api(_) => {
                for frame in self.api.feed(bytes) {
                    match frame {
                        Frame::TransmitRequest(f) => {
                            if f.frame_id != 0 {
                                let status = Frame::TransmitStatus(TransmitStatus {
                                    frame_id: f.frame_id,
                                    destination16: self.identity.address16,
                                    retry_count: 0,
                                    delivery_status: 0,
                                    discovery_status: 0,
                                });
                                self.push_frame(&status, &mut out.to_pc);
                            }
                            out.to_vehicle.push(f.data);
                        }
                        // The 802.15.4 radios answer both address widths alike.
                        Frame::Tx64(Tx64Request { frame_id, data, .. })
                        | Frame::Tx16(Tx16Request { frame_id, data, .. }) => {
                            if frame_id != 0 {
                                let status = Frame::TxStatus(TxStatus {
                                    frame_id,
                                    status: 0,
                                });
                                self.push_frame(&status, &mut out.to_pc);
                            }
                            out.to_vehicle.push(data);
                        }
                        Frame::AtCommand(f) => {
                            let r = self.at_response(f.frame_id, f.command, &f.parameter);
                            if f.frame_id != 0 {
                                self.push_frame(&Frame::AtResponse(r), &mut out.to_pc);
                            }
                        }
                        // A real radio ignores frames it does not accept on its UART.
                        _ => {}
                    }
                }
            }
        }
        out
    }

    /// Wire bytes delivering a payload from the vehicle to the PC.
    pub fn to_pc(&mut self, payload: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        match self.config.mode {
            LinkMode::Transparent => {
                let _ = encode_transparent_into(payload, self.config.max_payload_len, &mut out);
            }
            LinkMode::Api(_) => {
                let frame = match self.config.radio {
                    RadioFamily::Zigbee => Frame::ReceivePacket(ReceivePacket {
                        source64: self.identity.address64,
                        source16: self.identity.address16,
                        options: 0x01,
                        data: payload.to_vec(),
                    }),
                    RadioFamily::Ieee802154
                        if self.config.destination16 != crate::xbee::UNKNOWN_16 =>
                    {
                        Frame::Rx16(Rx16Packet {
                            source: self.identity.address16,
                            rssi_minus_dbm: 40,
                            options: 0,
                            data: payload.to_vec(),
                        })
                    }
                    RadioFamily::Ieee802154 => Frame::Rx64(Rx64Packet {
                        source: self.identity.address64,
                        rssi_minus_dbm: 40,
                        options: 0,
                        data: payload.to_vec(),
                    }),
                };
                self.push_frame(&frame, &mut out);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::{Inbound, PayloadCodec};

    #[test]
    fn pc_codec_and_bridge_understand_each_other() {
        for mode in [
            LinkMode::Api(ApiMode::Unescaped),
            LinkMode::Api(ApiMode::Escaped),
            LinkMode::Transparent,
        ] {
            for radio in [RadioFamily::Zigbee, RadioFamily::Ieee802154] {
                let cfg = LinkConfig::new(mode, radio);
                let mut pc = PayloadCodec::new(cfg);
                let mut bridge = RadioBridge::new(cfg, RadioIdentity::default());
                let (wire, id) = pc.encode_payload(&[1, 3, 0, 9]).unwrap();
                let out = bridge.from_pc(&wire);
                assert_eq!(out.to_vehicle, vec![vec![1, 3, 0, 9]]);
                let mut back = pc.feed(&out.to_pc);
                back.extend(pc.feed(&bridge.to_pc(&[1, 0x81, 0, 9])));
                let mut expect = Vec::new();
                if let Some(frame_id) = id {
                    expect.push(Inbound::Delivery {
                        frame_id,
                        status: 0,
                        ok: true,
                    });
                }
                expect.push(Inbound::Payload(vec![1, 0x81, 0, 9]));
                assert_eq!(back, expect, "{mode:?} {radio:?}");
            }
        }
    }

    #[test]
    fn answers_at_queries() {
        let cfg = LinkConfig::new(LinkMode::Api(ApiMode::Escaped), RadioFamily::Zigbee);
        let mut pc = PayloadCodec::new(cfg);
        let mut bridge = RadioBridge::new(cfg, RadioIdentity::default());
        let (wire, id) = pc.encode_at_command(*b"AP", &[]).unwrap();
        let out = bridge.from_pc(&wire);
        let back = pc.feed(&out.to_pc);
        assert_eq!(
            back,
            vec![Inbound::Frame(Frame::AtResponse(AtResponse {
                frame_id: id,
                command: *b"AP",
                status: 0,
                data: vec![2],
            }))]
        );
    }
}
