//! The byte examples of docs/protocol.md are produced by the code, so the document a firmware
//! author reads cannot drift from what `ipmc drive` sends.

use ipmc_link::protocol::{FaultCode, Message, SetDrive, Telemetry, VehicleState};
use ipmc_link::transparent::{crc16_ccitt, encode_transparent};
use ipmc_link::xbee::{
    encode_frame, ApiMode, Frame, ReceivePacket, TransmitRequest, Tx64Request, BROADCAST_64,
    UNKNOWN_16,
};
use ipmc_link::{hex, LinkConfig, LinkMode, PayloadCodec, RadioFamily};

const DOC: &str = include_str!("../../../docs/protocol.md");

#[track_caller]
fn documented(bytes: &[u8]) {
    let h = hex(bytes);
    assert!(DOC.contains(&h), "docs/protocol.md lacks the example\n{h}");
}

fn set_drive() -> Message {
    Message::SetDrive(SetDrive::new(7, 3.0, 0.5, 2.0).unwrap())
}

#[test]
fn message_examples() {
    documented(&set_drive().to_bytes());
    documented(&Message::Ack { seq: 7 }.to_bytes());
    documented(&Message::Ping { seq: 7 }.to_bytes());
    documented(&Message::Stop { seq: 8 }.to_bytes());
    let Message::SetDrive(cmd) = set_drive() else {
        unreachable!()
    };
    documented(
        &Message::Telemetry(Telemetry {
            seq: 7,
            supply_mv: 7400,
            applied: cmd.waveform,
            state: VehicleState::Driving,
        })
        .to_bytes(),
    );
    documented(
        &Message::Fault {
            code: FaultCode::LowSupply,
            detail: 5900,
        }
        .to_bytes(),
    );
}

#[test]
fn framed_examples() {
    let tx = Frame::TransmitRequest(TransmitRequest {
        frame_id: 1,
        destination64: BROADCAST_64,
        destination16: UNKNOWN_16,
        broadcast_radius: 0,
        options: 0,
        data: set_drive().to_bytes(),
    });
    documented(&encode_frame(&tx, ApiMode::Unescaped).unwrap());
    assert_eq!(
        encode_frame(&tx, ApiMode::Unescaped).unwrap(),
        encode_frame(&tx, ApiMode::Escaped).unwrap()
    );
    // The codec `ipmc drive` uses produces exactly that frame for its first message.
    let mut codec = PayloadCodec::new(LinkConfig::new(
        LinkMode::Api(ApiMode::Escaped),
        RadioFamily::Zigbee,
    ));
    assert_eq!(
        codec.encode_payload(&set_drive().to_bytes()).unwrap().0,
        encode_frame(&tx, ApiMode::Escaped).unwrap()
    );
    let rx = Frame::ReceivePacket(ReceivePacket {
        source64: 0x0013_A200_4151_0C0E,
        source16: 0x0001,
        options: 0x01,
        data: Message::Ack { seq: 7 }.to_bytes(),
    });
    documented(&encode_frame(&rx, ApiMode::Unescaped).unwrap());
    documented(&encode_frame(&rx, ApiMode::Escaped).unwrap());
    let tx64 = Frame::Tx64(Tx64Request {
        frame_id: 2,
        destination: 0x0013_A200_4151_0C0E,
        options: 0,
        data: Message::Stop { seq: 8 }.to_bytes(),
    });
    documented(&encode_frame(&tx64, ApiMode::Escaped).unwrap());
    documented(&encode_transparent(&set_drive().to_bytes()).unwrap());
    documented(&encode_transparent(&Message::Ack { seq: 7 }.to_bytes()).unwrap());
    documented(&encode_transparent(&Message::Ping { seq: 7 }.to_bytes()).unwrap());
    assert_eq!(crc16_ccitt(&set_drive().to_bytes()), 0x2BD5);
    assert_eq!(crc16_ccitt(b"123456789"), 0x29B1);
}
