//! The byte-fed streaming XBee API frame decoder: a state machine with no I/O.
//!
//! Feed it whatever the serial port returned, in pieces of any size; it returns the frames
//! completed by those bytes. It never panics and never allocates more than the configured
//! bound per frame. Damaged input is dropped and counted in [`DecoderStats`]:
//!
//! - bytes outside any frame (line noise, a radio left in transparent mode) are skipped
//!   until the next start delimiter `0x7E`;
//! - a zero or oversized length field, or a bad checksum, rejects the candidate frame;
//!   the decoder then rescans the bytes it had buffered after that `0x7E`, so a genuine frame
//!   swallowed by a bogus length (a stray `0x7E` in the noise followed by a plausible length)
//!   is still recovered;
//! - in API mode 2 an unescaped `0x7E` inside a frame can only be the start of the next frame,
//!   so the partial frame is dropped (counted as truncated) and decoding restarts there.

use std::collections::VecDeque;

use super::checksum::verify_checksum;
use super::frame::Frame;
use super::mode::{ApiMode, ESCAPE, ESCAPE_XOR, START_DELIMITER};

/// Default bound on frame data length. Digi's largest RF payloads are 256 bytes (DigiMesh)
/// plus at most 18 bytes of frame header; 512 leaves room for AT responses such as `ND`.
pub const DEFAULT_MAX_FRAME_DATA_LEN: usize = 512;

/// What the decoder dropped and decoded, cumulative since construction.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct DecoderStats {
    /// Bytes fed in.
    pub bytes_in: u64,
    /// Wire bytes that belonged to decoded frames.
    pub bytes_in_frames: u64,
    /// Bytes dropped: noise between frames and the start delimiters of rejected frames.
    pub bytes_discarded: u64,
    /// Frames decoded with a valid checksum.
    pub frames: u64,
    /// Candidate frames rejected for a bad checksum.
    pub bad_checksum: u64,
    /// Candidate frames rejected for a length above the bound.
    pub oversized: u64,
    /// Candidate frames rejected for a zero length.
    pub zero_length: u64,
    /// Partial frames cut off by a new start delimiter (API mode 2 only).
    pub truncated: u64,
    /// Frames with a valid checksum whose contents do not fit their frame type.
    pub malformed: u64,
    /// Partial frames abandoned because the line went quiet ([`Decoder::flush_partial`]).
    pub timed_out: u64,
}

impl DecoderStats {
    /// Candidate frames rejected for any reason.
    pub fn rejected(&self) -> u64 {
        self.bad_checksum
            + self.oversized
            + self.zero_length
            + self.truncated
            + self.malformed
            + self.timed_out
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// Skipping bytes until a start delimiter.
    Hunt,
    LengthHigh,
    LengthLow,
    Data,
    Checksum,
}

/// Streaming XBee API frame decoder.
#[derive(Debug, Clone)]
pub struct Decoder {
    mode: ApiMode,
    max_len: usize,
    state: State,
    /// The next byte is escaped (API mode 2).
    escape_pending: bool,
    /// Frame data length from the length field.
    len: usize,
    /// Unescaped frame data collected so far.
    data: Vec<u8>,
    /// Wire bytes of the candidate frame since its start delimiter, kept for rescanning.
    raw: Vec<u8>,
    /// Bytes to process before new input: the rescan of a rejected candidate.
    replay: VecDeque<u8>,
    stats: DecoderStats,
}

impl Decoder {
    /// A decoder for `mode` with the [`DEFAULT_MAX_FRAME_DATA_LEN`] bound.
    pub fn new(mode: ApiMode) -> Self {
        Self::with_max_len(mode, DEFAULT_MAX_FRAME_DATA_LEN)
    }

    /// A decoder rejecting frames whose data is longer than `max_frame_data_len` bytes
    /// (clamped to 1 ..= 65535).
    pub fn with_max_len(mode: ApiMode, max_frame_data_len: usize) -> Self {
        Self {
            mode,
            max_len: max_frame_data_len.clamp(1, 0xFFFF),
            state: State::Hunt,
            escape_pending: false,
            len: 0,
            data: Vec::new(),
            raw: Vec::new(),
            replay: VecDeque::new(),
            stats: DecoderStats::default(),
        }
    }

    /// The API mode this decoder expects.
    pub fn mode(&self) -> ApiMode {
        self.mode
    }

    /// Counters of what was decoded and dropped.
    pub fn stats(&self) -> DecoderStats {
        self.stats
    }

    /// Bytes held in a partial frame, not yet decoded or discarded.
    pub fn buffered(&self) -> usize {
        self.raw.len() + self.replay.len()
    }

    /// Feeds `bytes` and returns the frames they complete, in order.
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Frame> {
        let mut frames = Vec::new();
        self.feed_with(bytes, |f| frames.push(f));
        frames
    }

    /// Feeds `bytes`, calling `on_frame` for every completed frame.
    pub fn feed_with(&mut self, bytes: &[u8], mut on_frame: impl FnMut(Frame)) {
        self.stats.bytes_in += bytes.len() as u64;
        for &b in bytes {
            self.step(b, &mut on_frame);
            // A rejected candidate queues its bytes again; process them before the next input
            // byte so frames come out in wire order.
            while let Some(r) = self.replay.pop_front() {
                self.step(r, &mut on_frame);
            }
        }
    }

    /// Abandons a partial frame because the line went quiet, and rescans its bytes.
    ///
    /// A radio writes a frame's bytes back to back, so a long gap inside a frame means it was
    /// broken. Calling this after a quiet spell bounds how long a corrupted length field (API
    /// mode 1 has no other way to notice) can hold back the frames behind it; the rescan
    /// returns any frame it had swallowed.
    pub fn flush_partial(&mut self) -> Vec<Frame> {
        let mut frames = Vec::new();
        // Each rejection drops at least one byte for good, so this many rounds suffice.
        let mut rounds = self.raw.len() + self.replay.len() + 1;
        while self.state != State::Hunt && rounds > 0 {
            rounds -= 1;
            self.stats.timed_out += 1;
            self.reject();
            while let Some(r) = self.replay.pop_front() {
                self.step(r, &mut |f| frames.push(f));
            }
        }
        frames
    }

    /// Drops any partial frame (e.g. after reopening the port), counting its bytes as
    /// discarded.
    pub fn reset(&mut self) {
        self.stats.bytes_discarded += (self.raw.len() + self.replay.len()) as u64;
        self.raw.clear();
        self.replay.clear();
        self.data.clear();
        self.state = State::Hunt;
        self.escape_pending = false;
    }

    fn step(&mut self, wire: u8, on_frame: &mut impl FnMut(Frame)) {
        if self.state == State::Hunt {
            if wire == START_DELIMITER {
                self.begin(wire);
            } else {
                self.stats.bytes_discarded += 1;
            }
            return;
        }
        if self.mode == ApiMode::Escaped && wire == START_DELIMITER {
            // Escaping guarantees a raw 0x7E is always a start delimiter: the frame in
            // progress was cut short. Nothing in it can be a frame start, so drop it whole.
            self.stats.truncated += 1;
            self.stats.bytes_discarded += self.raw.len() as u64;
            self.begin(wire);
            return;
        }
        self.raw.push(wire);
        let byte = if self.mode == ApiMode::Escaped {
            if self.escape_pending {
                self.escape_pending = false;
                wire ^ ESCAPE_XOR
            } else if wire == ESCAPE {
                self.escape_pending = true;
                return;
            } else {
                wire
            }
        } else {
            wire
        };
        match self.state {
            State::Hunt => {}
            State::LengthHigh => {
                self.len = usize::from(byte) << 8;
                self.state = State::LengthLow;
            }
            State::LengthLow => {
                self.len |= usize::from(byte);
                if self.len == 0 {
                    self.stats.zero_length += 1;
                    self.reject();
                } else if self.len > self.max_len {
                    self.stats.oversized += 1;
                    self.reject();
                } else {
                    self.data.clear();
                    self.data.reserve(self.len);
                    self.state = State::Data;
                }
            }
            State::Data => {
                self.data.push(byte);
                if self.data.len() == self.len {
                    self.state = State::Checksum;
                }
            }
            State::Checksum => {
                if verify_checksum(&self.data, byte) {
                    let wire_len = self.raw.len() as u64;
                    self.raw.clear();
                    self.state = State::Hunt;
                    match Frame::parse(&self.data) {
                        Ok(frame) => {
                            self.stats.frames += 1;
                            self.stats.bytes_in_frames += wire_len;
                            on_frame(frame);
                        }
                        Err(_) => {
                            self.stats.malformed += 1;
                            self.stats.bytes_discarded += wire_len;
                        }
                    }
                } else {
                    self.stats.bad_checksum += 1;
                    self.reject();
                }
            }
        }
    }

    fn begin(&mut self, delimiter: u8) {
        self.raw.clear();
        self.raw.push(delimiter);
        self.data.clear();
        self.escape_pending = false;
        self.state = State::LengthHigh;
    }

    /// Drops the candidate's start delimiter and rescans the rest of its bytes.
    fn reject(&mut self) {
        self.stats.bytes_discarded += 1;
        // raw[0] is the start delimiter; everything after it goes back in front of any
        // pending replay, in order.
        for &b in self.raw[1..].iter().rev() {
            self.replay.push_front(b);
        }
        self.raw.clear();
        self.data.clear();
        self.escape_pending = false;
        self.state = State::Hunt;
    }
}

#[cfg(test)]
mod tests {
    use super::super::encoder::encode_frame;
    use super::super::frame::*;
    use super::*;

    fn at_ni() -> Frame {
        Frame::AtCommand(AtCommand {
            frame_id: 1,
            command: *b"NI",
            parameter: vec![],
        })
    }

    #[test]
    fn decodes_byte_by_byte() {
        let wire = [0x7E, 0x00, 0x04, 0x08, 0x01, 0x4E, 0x49, 0x5F];
        let mut d = Decoder::new(ApiMode::Unescaped);
        let mut got = Vec::new();
        for b in wire {
            got.extend(d.feed(&[b]));
        }
        assert_eq!(got, vec![at_ni()]);
        assert_eq!(d.stats().frames, 1);
        assert_eq!(d.stats().bytes_in_frames, 8);
        assert_eq!(d.buffered(), 0);
    }

    #[test]
    fn bad_checksum_is_rejected_and_counted() {
        let wire = [0x7E, 0x00, 0x04, 0x08, 0x01, 0x4E, 0x49, 0x5E];
        let mut d = Decoder::new(ApiMode::Unescaped);
        assert!(d.feed(&wire).is_empty());
        assert_eq!(d.stats().bad_checksum, 1);
        assert_eq!(d.stats().bytes_discarded, 8);
    }

    #[test]
    fn oversized_length_is_rejected_immediately() {
        let mut d = Decoder::with_max_len(ApiMode::Unescaped, 100);
        let mut wire = vec![0x7E, 0x01, 0x00];
        wire.extend(encode_frame(&at_ni(), ApiMode::Unescaped).unwrap());
        assert_eq!(d.feed(&wire), vec![at_ni()]);
        assert_eq!(d.stats().oversized, 1);
        assert_eq!(d.stats().bytes_discarded, 3);
    }

    #[test]
    fn bogus_length_that_swallows_a_frame_is_rescanned() {
        // A stray 0x7E with a plausible length in the noise must not cost the next frame.
        let mut wire = vec![0x7E, 0x00, 0x06];
        wire.extend(encode_frame(&at_ni(), ApiMode::Unescaped).unwrap());
        let mut d = Decoder::new(ApiMode::Unescaped);
        assert_eq!(d.feed(&wire), vec![at_ni()]);
        assert_eq!(d.stats().bad_checksum, 1);
    }

    #[test]
    fn api2_restarts_on_unescaped_delimiter() {
        let good = encode_frame(&at_ni(), ApiMode::Escaped).unwrap();
        let mut wire = good[..5].to_vec();
        wire.extend(&good);
        let mut d = Decoder::new(ApiMode::Escaped);
        assert_eq!(d.feed(&wire), vec![at_ni()]);
        assert_eq!(d.stats().truncated, 1);
        assert_eq!(d.stats().bytes_discarded, 5);
    }

    #[test]
    fn zero_length_is_rejected() {
        let mut d = Decoder::new(ApiMode::Unescaped);
        assert!(d.feed(&[0x7E, 0x00, 0x00, 0xFF]).is_empty());
        assert_eq!(d.stats().zero_length, 1);
        assert_eq!(d.stats().bytes_discarded, 4);
    }

    #[test]
    fn flush_partial_recovers_a_swallowed_frame() {
        // A corrupted length of 300 would hold the next frame back until 300 more bytes came.
        let mut wire = vec![0x7E, 0x01, 0x2C, 0x10];
        wire.extend(encode_frame(&at_ni(), ApiMode::Unescaped).unwrap());
        let mut d = Decoder::new(ApiMode::Unescaped);
        assert!(d.feed(&wire).is_empty());
        assert_eq!(d.flush_partial(), vec![at_ni()]);
        assert_eq!(d.buffered(), 0);
        assert_eq!(d.stats().timed_out, 1);
        assert_eq!(d.stats().bytes_discarded, 4);
    }

    #[test]
    fn reset_drops_partial_frame() {
        let mut d = Decoder::new(ApiMode::Unescaped);
        d.feed(&[0x7E, 0x00, 0x04, 0x08]);
        assert_eq!(d.buffered(), 4);
        d.reset();
        assert_eq!(d.buffered(), 0);
        assert_eq!(d.stats().bytes_discarded, 4);
    }
}
