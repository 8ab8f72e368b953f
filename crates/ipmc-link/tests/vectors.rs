//! Digi's published example frames (see shared/notes/ecosystem-facts.md), encoded and decoded
//! in both API modes, byte for byte.

use ipmc_link::xbee::{
    encode_frame, ApiMode, AtCommand, Decoder, Frame, TransmitRequest, TransmitStatus, UNKNOWN_16,
};

fn at_ni() -> Frame {
    Frame::AtCommand(AtCommand {
        frame_id: 0x01,
        command: *b"NI",
        parameter: vec![],
    })
}

fn tx_request() -> Frame {
    Frame::TransmitRequest(TransmitRequest {
        frame_id: 0x01,
        destination64: 0x0013_A200_400A_0127,
        destination16: UNKNOWN_16,
        broadcast_radius: 0,
        options: 0,
        data: b"TxData0A".to_vec(),
    })
}

fn tx_status() -> Frame {
    Frame::TransmitStatus(TransmitStatus {
        frame_id: 0x01,
        destination16: 0x7D84,
        retry_count: 0,
        delivery_status: 0,
        discovery_status: 1,
    })
}

const AT_NI: [u8; 8] = [0x7E, 0x00, 0x04, 0x08, 0x01, 0x4E, 0x49, 0x5F];

const TX_REQUEST_API1: [u8; 26] = [
    0x7E, 0x00, 0x16, 0x10, 0x01, 0x00, 0x13, 0xA2, 0x00, 0x40, 0x0A, 0x01, 0x27, 0xFF, 0xFE, 0x00,
    0x00, 0x54, 0x78, 0x44, 0x61, 0x74, 0x61, 0x30, 0x41, 0x13,
];

const TX_STATUS_API1: [u8; 11] = [
    0x7E, 0x00, 0x07, 0x8B, 0x01, 0x7D, 0x84, 0x00, 0x00, 0x01, 0x71,
];

fn tx_request_api2() -> Vec<u8> {
    // Both the address byte 0x13 and the checksum 0x13 are escaped to 7D 33.
    let mut v = vec![
        0x7E, 0x00, 0x16, 0x10, 0x01, 0x00, 0x7D, 0x33, 0xA2, 0x00, 0x40, 0x0A, 0x01, 0x27,
    ];
    v.extend([
        0xFF, 0xFE, 0x00, 0x00, 0x54, 0x78, 0x44, 0x61, 0x74, 0x61, 0x30, 0x41, 0x7D, 0x33,
    ]);
    v
}

fn tx_status_api2() -> Vec<u8> {
    vec![
        0x7E, 0x00, 0x07, 0x8B, 0x01, 0x7D, 0x5D, 0x84, 0x00, 0x00, 0x01, 0x71,
    ]
}

#[test]
fn encoder_reproduces_published_frames() {
    assert_eq!(encode_frame(&at_ni(), ApiMode::Unescaped).unwrap(), AT_NI);
    assert_eq!(encode_frame(&at_ni(), ApiMode::Escaped).unwrap(), AT_NI);
    assert_eq!(
        encode_frame(&tx_request(), ApiMode::Unescaped).unwrap(),
        TX_REQUEST_API1
    );
    assert_eq!(
        encode_frame(&tx_request(), ApiMode::Escaped).unwrap(),
        tx_request_api2()
    );
    assert_eq!(
        encode_frame(&tx_status(), ApiMode::Unescaped).unwrap(),
        TX_STATUS_API1
    );
    assert_eq!(
        encode_frame(&tx_status(), ApiMode::Escaped).unwrap(),
        tx_status_api2()
    );
}

#[test]
fn decoder_reads_published_frames_back_to_back() {
    let mut api1 = AT_NI.to_vec();
    api1.extend(TX_REQUEST_API1);
    api1.extend(TX_STATUS_API1);
    let mut d = Decoder::new(ApiMode::Unescaped);
    assert_eq!(d.feed(&api1), vec![at_ni(), tx_request(), tx_status()]);
    assert_eq!(d.stats().bytes_discarded, 0);

    let mut api2 = AT_NI.to_vec();
    api2.extend(tx_request_api2());
    api2.extend(tx_status_api2());
    let mut d = Decoder::new(ApiMode::Escaped);
    // In pieces of three bytes, as a slow UART would deliver them.
    let mut got = Vec::new();
    for chunk in api2.chunks(3) {
        got.extend(d.feed(chunk));
    }
    assert_eq!(got, vec![at_ni(), tx_request(), tx_status()]);
    assert_eq!(d.stats().frames, 3);
    assert_eq!(d.stats().bytes_in_frames, api2.len() as u64);
}

#[test]
fn an_api1_frame_read_as_api2_fails_safely() {
    // A radio in AP=1 talking to a decoder set to AP=2: the transmit status holds a raw 0x7D,
    // which the API 2 decoder takes for an escape, so the frame comes up one byte short. It
    // must never be misread; the next start delimiter cuts it off and the next frame (which
    // has no special bytes) decodes.
    let mut d = Decoder::new(ApiMode::Escaped);
    assert!(d.feed(&TX_STATUS_API1).is_empty());
    assert_eq!(d.feed(&AT_NI), vec![at_ni()]);
    assert_eq!(d.stats().truncated, 1);
    assert_eq!(d.stats().bytes_discarded, TX_STATUS_API1.len() as u64);
}
