//! Property tests of the framing layers: every frame type round-trips in both API modes, and
//! random garbage and bit flips between and inside frames never panic the decoders and cost
//! at most the frames they touched.

use ipmc_link::protocol::{FaultCode, Message, SetDrive, Telemetry, VehicleState, Waveform};
use ipmc_link::transparent::{encode_transparent, TransparentDecoder};
use ipmc_link::xbee::*;
use proptest::prelude::*;

fn data() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(any::<u8>(), 0..60)
}

fn arb_frame() -> impl Strategy<Value = Frame> {
    let known = [0x00u8, 0x01, 0x08, 0x10, 0x80, 0x81, 0x88, 0x89, 0x8B, 0x90];
    prop_oneof![
        (any::<u8>(), any::<[u8; 2]>(), data()).prop_map(|(frame_id, command, parameter)| {
            Frame::AtCommand(AtCommand {
                frame_id,
                command,
                parameter,
            })
        }),
        (any::<u8>(), any::<[u8; 2]>(), any::<u8>(), data()).prop_map(
            |(frame_id, command, status, data)| Frame::AtResponse(AtResponse {
                frame_id,
                command,
                status,
                data
            })
        ),
        (any::<u8>(), any::<u64>(), any::<u8>(), data()).prop_map(
            |(frame_id, destination, options, data)| Frame::Tx64(Tx64Request {
                frame_id,
                destination,
                options,
                data
            })
        ),
        (any::<u8>(), any::<u16>(), any::<u8>(), data()).prop_map(
            |(frame_id, destination, options, data)| Frame::Tx16(Tx16Request {
                frame_id,
                destination,
                options,
                data
            })
        ),
        (any::<u64>(), any::<u8>(), any::<u8>(), data()).prop_map(
            |(source, rssi_minus_dbm, options, data)| Frame::Rx64(Rx64Packet {
                source,
                rssi_minus_dbm,
                options,
                data
            })
        ),
        (any::<u16>(), any::<u8>(), any::<u8>(), data()).prop_map(
            |(source, rssi_minus_dbm, options, data)| Frame::Rx16(Rx16Packet {
                source,
                rssi_minus_dbm,
                options,
                data
            })
        ),
        (any::<u8>(), any::<u8>())
            .prop_map(|(frame_id, status)| Frame::TxStatus(TxStatus { frame_id, status })),
        (
            any::<u8>(),
            any::<u64>(),
            any::<u16>(),
            any::<u8>(),
            any::<u8>(),
            data()
        )
            .prop_map(
                |(frame_id, destination64, destination16, broadcast_radius, options, data)| {
                    Frame::TransmitRequest(TransmitRequest {
                        frame_id,
                        destination64,
                        destination16,
                        broadcast_radius,
                        options,
                        data,
                    })
                }
            ),
        (
            any::<u8>(),
            any::<u16>(),
            any::<u8>(),
            any::<u8>(),
            any::<u8>()
        )
            .prop_map(
                |(frame_id, destination16, retry_count, delivery_status, discovery_status)| {
                    Frame::TransmitStatus(TransmitStatus {
                        frame_id,
                        destination16,
                        retry_count,
                        delivery_status,
                        discovery_status,
                    })
                }
            ),
        (any::<u64>(), any::<u16>(), any::<u8>(), data()).prop_map(
            |(source64, source16, options, data)| Frame::ReceivePacket(ReceivePacket {
                source64,
                source16,
                options,
                data
            })
        ),
        (
            any::<u8>().prop_filter("unknown type", move |t| !known.contains(t)),
            data()
        )
            .prop_map(|(frame_type, data)| Frame::Unknown { frame_type, data }),
    ]
}

fn arb_mode() -> impl Strategy<Value = ApiMode> {
    prop_oneof![Just(ApiMode::Unescaped), Just(ApiMode::Escaped)]
}

fn arb_message() -> impl Strategy<Value = Message> {
    let waveform = (0.0f64..=5.0, -5.0f64..=5.0, 0.0f64..=20.0)
        .prop_filter_map("within rating", |(a, b, f)| Waveform::new(a, b, f).ok());
    prop_oneof![
        (any::<u16>(), waveform.clone())
            .prop_map(|(seq, waveform)| Message::SetDrive(SetDrive { seq, waveform })),
        any::<u16>().prop_map(|seq| Message::Stop { seq }),
        any::<u16>().prop_map(|seq| Message::Ping { seq }),
        any::<u16>().prop_map(|seq| Message::Ack { seq }),
        (any::<u16>(), any::<u16>(), waveform, 0u8..4).prop_map(|(seq, supply_mv, applied, s)| {
            Message::Telemetry(Telemetry {
                seq,
                supply_mv,
                applied,
                state: VehicleState::from_code(s).unwrap_or(VehicleState::Stopped),
            })
        }),
        (any::<u8>(), any::<u16>()).prop_map(|(c, detail)| Message::Fault {
            code: FaultCode::from_code(c),
            detail
        }),
    ]
}

/// Wire bytes of `frames` with garbage before each, then bit flips at `flips` (positions
/// taken modulo the length). Returns the bytes and, per frame, whether a flip hit it.
fn damaged_stream(
    frames: &[Vec<u8>],
    garbage: &[Vec<u8>],
    flips: &[(usize, u8)],
) -> (Vec<u8>, Vec<bool>) {
    let mut wire = Vec::new();
    let mut spans = Vec::new();
    for (k, f) in frames.iter().enumerate() {
        wire.extend(&garbage[k % garbage.len().max(1)]);
        let start = wire.len();
        wire.extend(f);
        spans.push(start..wire.len());
    }
    let mut damaged = vec![false; frames.len()];
    if !wire.is_empty() {
        for &(pos, mask) in flips {
            let p = pos % wire.len();
            wire[p] ^= mask.max(1);
            for (k, s) in spans.iter().enumerate() {
                if s.contains(&p) {
                    damaged[k] = true;
                }
            }
        }
    }
    (wire, damaged)
}

/// Whether `sub` is a subsequence of `all`.
fn is_subsequence<T: PartialEq>(sub: &[&T], all: &[T]) -> bool {
    let mut it = all.iter();
    sub.iter().all(|s| it.any(|a| a == *s))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1024, .. ProptestConfig::default() })]

    #[test]
    fn every_frame_type_round_trips(frame in arb_frame(), mode in arb_mode(), chunk in 1usize..9) {
        let wire = encode_frame(&frame, mode).unwrap();
        if mode == ApiMode::Escaped {
            // After the delimiter, no special byte may appear unescaped.
            for &b in &wire[1..] {
                prop_assert!(b != 0x7E && b != 0x11 && b != 0x13);
            }
        }
        let mut d = Decoder::new(mode);
        let mut got = Vec::new();
        for piece in wire.chunks(chunk) {
            got.extend(d.feed(piece));
        }
        prop_assert_eq!(got, vec![frame]);
        prop_assert_eq!(d.stats().bytes_discarded, 0);
        prop_assert_eq!(d.buffered(), 0);
    }

    #[test]
    fn every_message_round_trips(m in arb_message()) {
        prop_assert_eq!(Message::parse(&m.to_bytes()).unwrap(), m);
    }

    #[test]
    fn messages_inside_frames_round_trip(m in arb_message(), mode in arb_mode()) {
        let frame = Frame::ReceivePacket(ReceivePacket {
            source64: 0x0013_A200_4151_0C0E,
            source16: 0x0001,
            options: 1,
            data: m.to_bytes(),
        });
        let mut d = Decoder::new(mode);
        let got = d.feed(&encode_frame(&frame, mode).unwrap());
        prop_assert_eq!(got.len(), 1);
        prop_assert_eq!(Message::parse(got[0].received_payload().unwrap()).unwrap(), m);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2000), mode in arb_mode()) {
        let mut d = Decoder::with_max_len(mode, 128);
        d.feed(&bytes);
        d.flush_partial();
        let s = d.stats();
        prop_assert_eq!(s.bytes_in, bytes.len() as u64);
        prop_assert_eq!(s.bytes_in_frames + s.bytes_discarded + d.buffered() as u64, s.bytes_in);
        let mut t = TransparentDecoder::new(64);
        t.feed(&bytes);
        for p in t.feed(&[0]) {
            prop_assert!(p.len() <= 64);
        }
        // Arbitrary bytes are not protocol messages, or are valid ones; parse never panics.
        let _ = Message::parse(&bytes);
    }

    #[test]
    fn garbage_and_flips_cost_at_most_the_damaged_frames(
        frames in prop::collection::vec(arb_frame(), 1..8),
        garbage in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..24), 1..8),
        flips in prop::collection::vec((any::<usize>(), any::<u8>()), 0..4),
        mode in arb_mode(),
    ) {
        let encoded: Vec<Vec<u8>> = frames.iter().map(|f| encode_frame(f, mode).unwrap()).collect();
        let (wire, damaged) = damaged_stream(&encoded, &garbage, &flips);
        let mut d = Decoder::with_max_len(mode, 256);
        let mut got = d.feed(&wire);
        // The line goes quiet: partial candidates are abandoned and rescanned.
        got.extend(d.flush_partial());
        let intact: Vec<&Frame> = frames.iter().zip(&damaged).filter(|(_, d)| !**d).map(|(f, _)| f).collect();
        let spurious = got.iter().any(|g| !frames.contains(g));
        // An intact frame can only be lost under a spurious frame: noise that passed the 8-bit
        // checksum by chance (about 1 in 256 per bogus candidate) and covered it.
        prop_assert!(
            spurious || is_subsequence(&intact, &got),
            "intact frames lost: damaged {:?}, got {} frames", damaged, got.len()
        );
        let s = d.stats();
        prop_assert_eq!(s.bytes_in_frames + s.bytes_discarded + d.buffered() as u64, s.bytes_in);
    }

    #[test]
    fn transparent_framing_costs_at_most_the_damaged_frames(
        payloads in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..40), 1..8),
        garbage in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..24), 1..8),
        flips in prop::collection::vec((any::<usize>(), any::<u8>()), 0..4),
    ) {
        let encoded: Vec<Vec<u8>> = payloads.iter().map(|p| encode_transparent(p).unwrap()).collect();
        let (wire, damaged) = damaged_stream(&encoded, &garbage, &flips);
        let mut d = TransparentDecoder::default();
        let got = d.feed(&wire);
        let intact: Vec<&Vec<u8>> = payloads.iter().zip(&damaged).filter(|(_, d)| !**d).map(|(p, _)| p).collect();
        let spurious = got.iter().any(|g| !payloads.contains(g));
        prop_assert!(spurious || is_subsequence(&intact, &got));
    }
}
