//! Framing for radios left in transparent (AT) mode.
//!
//! In transparent mode an XBee forwards raw UART bytes over the air, so the application
//! payload needs its own delimiting and its own corruption check. Each payload travels as
//!
//! ```text
//! 00 | COBS(payload | CRC-16/CCITT-FALSE(payload), big endian) | 00
//! ```
//!
//! COBS removes every `0x00` from the block, so `0x00` delimits frames unambiguously and a
//! receiver resynchronises at the next delimiter. The leading `0x00` closes off any noise
//! that arrived since the previous frame, so noise between frames never costs an intact
//! frame; empty frames (two delimiters in a row) are skipped silently.

mod cobs;
mod crc;

pub use cobs::{cobs_decode, cobs_encode_into};
pub use crc::crc16_ccitt;

use crate::error::LinkError;

/// The frame delimiter.
pub const DELIMITER: u8 = 0x00;
/// Default bound on the payload length, matching the largest XBee RF payload (256 bytes).
pub const DEFAULT_MAX_PAYLOAD_LEN: usize = 256;

/// Appends the transparent-mode frame of `payload` to `out`.
pub fn encode_transparent_into(
    payload: &[u8],
    max_payload_len: usize,
    out: &mut Vec<u8>,
) -> Result<(), LinkError> {
    if payload.len() > max_payload_len {
        return Err(LinkError::PayloadTooLong {
            len: payload.len(),
            max: max_payload_len,
        });
    }
    let mut block = Vec::with_capacity(payload.len() + 2);
    block.extend_from_slice(payload);
    block.extend_from_slice(&crc16_ccitt(payload).to_be_bytes());
    out.push(DELIMITER);
    cobs_encode_into(&block, out);
    out.push(DELIMITER);
    Ok(())
}

/// The transparent-mode frame of `payload` as a new vector.
pub fn encode_transparent(payload: &[u8]) -> Result<Vec<u8>, LinkError> {
    let mut out = Vec::new();
    encode_transparent_into(payload, DEFAULT_MAX_PAYLOAD_LEN, &mut out)?;
    Ok(out)
}

/// What the transparent-mode decoder decoded and dropped, cumulative.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct TransparentStats {
    /// Bytes fed in.
    pub bytes_in: u64,
    /// Payloads decoded with a valid CRC.
    pub frames: u64,
    /// Blocks that are not valid COBS or are shorter than a CRC.
    pub bad_framing: u64,
    /// Blocks with a CRC mismatch.
    pub bad_crc: u64,
    /// Blocks longer than the bound (dropped up to the next delimiter).
    pub oversized: u64,
    /// Bytes dropped with rejected blocks.
    pub bytes_discarded: u64,
    /// Partial blocks dropped because the line went quiet.
    pub timed_out: u64,
}

impl TransparentStats {
    /// Blocks rejected for any reason.
    pub fn rejected(&self) -> u64 {
        self.bad_framing + self.bad_crc + self.oversized + self.timed_out
    }
}

/// Streaming decoder of the transparent-mode framing; no I/O, never panics.
#[derive(Debug, Clone)]
pub struct TransparentDecoder {
    max_block_len: usize,
    block: Vec<u8>,
    /// The current block overflowed; skip to the next delimiter.
    overflowed: bool,
    stats: TransparentStats,
}

impl Default for TransparentDecoder {
    fn default() -> Self {
        Self::new(DEFAULT_MAX_PAYLOAD_LEN)
    }
}

impl TransparentDecoder {
    /// A decoder accepting payloads of up to `max_payload_len` bytes.
    pub fn new(max_payload_len: usize) -> Self {
        let block = max_payload_len + 2;
        Self {
            // COBS adds one code byte per 254 bytes, plus the first.
            max_block_len: block + block / 254 + 1,
            block: Vec::new(),
            overflowed: false,
            stats: TransparentStats::default(),
        }
    }

    /// Counters of what was decoded and dropped.
    pub fn stats(&self) -> TransparentStats {
        self.stats
    }

    /// Bytes of a partial block held.
    pub fn buffered(&self) -> usize {
        self.block.len()
    }

    /// Drops a partial block because the line went quiet (the next delimiter would reject
    /// it anyway; this only frees the buffer sooner).
    pub fn flush_partial(&mut self) {
        if !self.block.is_empty() || self.overflowed {
            self.stats.timed_out += 1;
        }
        self.reset();
    }

    /// Drops any partial block.
    pub fn reset(&mut self) {
        self.stats.bytes_discarded += self.block.len() as u64;
        self.block.clear();
        self.overflowed = false;
    }

    /// Feeds `bytes` and returns the payloads they complete.
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Vec<u8>> {
        let mut out = Vec::new();
        self.stats.bytes_in += bytes.len() as u64;
        for &b in bytes {
            if b != DELIMITER {
                if self.overflowed {
                    self.stats.bytes_discarded += 1;
                } else if self.block.len() >= self.max_block_len {
                    self.stats.oversized += 1;
                    self.stats.bytes_discarded += self.block.len() as u64 + 1;
                    self.block.clear();
                    self.overflowed = true;
                } else {
                    self.block.push(b);
                }
                continue;
            }
            // A delimiter: close the block.
            if self.overflowed {
                self.overflowed = false;
                self.stats.bytes_discarded += 1;
                continue;
            }
            if self.block.is_empty() {
                continue;
            }
            let block = std::mem::take(&mut self.block);
            match cobs_decode(&block) {
                Some(mut data) if data.len() >= 2 => {
                    let crc = u16::from_be_bytes([data[data.len() - 2], data[data.len() - 1]]);
                    data.truncate(data.len() - 2);
                    if crc16_ccitt(&data) == crc {
                        self.stats.frames += 1;
                        out.push(data);
                    } else {
                        self.stats.bad_crc += 1;
                        self.stats.bytes_discarded += block.len() as u64;
                    }
                }
                _ => {
                    self.stats.bad_framing += 1;
                    self.stats.bytes_discarded += block.len() as u64;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn documented_example() {
        // The Ping example of docs/protocol.md: payload 01 03 00 07.
        let wire = encode_transparent(&[0x01, 0x03, 0x00, 0x07]).unwrap();
        let crc = crc16_ccitt(&[0x01, 0x03, 0x00, 0x07]).to_be_bytes();
        assert_eq!(
            wire,
            vec![0x00, 0x03, 0x01, 0x03, 0x04, 0x07, crc[0], crc[1], 0x00]
        );
        let mut d = TransparentDecoder::default();
        assert_eq!(d.feed(&wire), vec![vec![0x01, 0x03, 0x00, 0x07]]);
    }

    #[test]
    fn corruption_is_detected_and_next_frame_survives() {
        let a = encode_transparent(b"first").unwrap();
        let b = encode_transparent(b"second").unwrap();
        let mut wire = a.clone();
        wire[3] ^= 0x10;
        wire.extend(b"noise without delimiters");
        wire.extend(&b);
        let mut d = TransparentDecoder::default();
        assert_eq!(d.feed(&wire), vec![b"second".to_vec()]);
        assert_eq!(d.stats().frames, 1);
        assert!(d.stats().rejected() >= 2);
    }

    #[test]
    fn oversized_blocks_are_skipped() {
        let mut d = TransparentDecoder::new(8);
        let mut wire = vec![0x00];
        wire.extend(std::iter::repeat_n(0x55, 100));
        wire.extend(encode_transparent(b"ok").unwrap());
        assert_eq!(d.feed(&wire), vec![b"ok".to_vec()]);
        assert_eq!(d.stats().oversized, 1);
        assert!(encode_transparent_into(&[0; 9], 8, &mut Vec::new()).is_err());
    }
}
