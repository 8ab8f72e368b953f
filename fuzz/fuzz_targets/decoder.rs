//! Fuzzes the byte-fed decoders of the radio link: XBee API frames in API modes 1 and 2, the
//! transparent-mode COBS/CRC framing, and the vehicle protocol's message parser.
//!
//! The first input byte chooses how the rest is cut into reads (as a serial port would return
//! it); the checks are the decoders' promises: no panic, every byte accounted for (decoded,
//! discarded or still buffered), every decoded frame re-encodes to a frame that decodes to
//! itself, and every parsed message re-serialises to the bytes it came from.
//!
//! Run: `cd fuzz && cargo +nightly fuzz run decoder -- -max_total_time=300`

#![no_main]

use ipmc_link::transparent::TransparentDecoder;
use ipmc_link::xbee::{encode_frame, ApiMode, Decoder};
use ipmc_link::Message;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&chunking, bytes)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(chunking % 32) + 1;
    for mode in [ApiMode::Unescaped, ApiMode::Escaped] {
        let mut d = Decoder::with_max_len(mode, 300);
        let mut frames = Vec::new();
        for piece in bytes.chunks(chunk) {
            frames.extend(d.feed(piece));
        }
        frames.extend(d.flush_partial());
        let s = d.stats();
        assert_eq!(s.bytes_in, bytes.len() as u64);
        assert_eq!(
            s.bytes_in_frames + s.bytes_discarded + d.buffered() as u64,
            s.bytes_in
        );
        assert_eq!(d.buffered(), 0);
        for f in frames {
            let wire = encode_frame(&f, mode).expect("a decoded frame fits the length field");
            let mut again = Decoder::with_max_len(mode, 300);
            assert_eq!(again.feed(&wire), vec![f.clone()]);
            if let Some(p) = f.received_payload().or(f.transmit_payload()) {
                if let Ok(m) = Message::parse(p) {
                    assert_eq!(m.to_bytes(), p);
                }
            }
        }
    }
    let mut t = TransparentDecoder::new(256);
    for piece in bytes.chunks(chunk) {
        for p in t.feed(piece) {
            assert!(p.len() <= 256);
            if let Ok(m) = Message::parse(&p) {
                assert_eq!(m.to_bytes(), p);
            }
        }
    }
    if let Ok(m) = Message::parse(bytes) {
        assert_eq!(m.to_bytes(), bytes);
    }
});
