//! The pure XBee API frame encoder: `7E | length (u16 BE) | frame data | checksum`.
//!
//! The length counts the unescaped frame data only; in API mode 2 every byte after the start
//! delimiter is escaped where needed (see [`super::mode`]).

use super::checksum::checksum;
use super::frame::Frame;
use super::mode::{push_escaped, ApiMode, START_DELIMITER};
use crate::error::LinkError;

/// The largest frame data the 16-bit length field can describe.
pub const MAX_LENGTH_FIELD: usize = 0xFFFF;

/// Appends the wire bytes of `frame` to `out`.
///
/// Fails only if the frame data would not fit the 16-bit length field; `out` is left
/// unchanged then.
pub fn encode_frame_into(frame: &Frame, mode: ApiMode, out: &mut Vec<u8>) -> Result<(), LinkError> {
    let data = frame.frame_data();
    encode_frame_data_into(&data, mode, out)
}

/// Encodes `frame` into a new vector of wire bytes.
pub fn encode_frame(frame: &Frame, mode: ApiMode) -> Result<Vec<u8>, LinkError> {
    let mut out = Vec::new();
    encode_frame_into(frame, mode, &mut out)?;
    Ok(out)
}

/// Wraps raw frame data (type byte first) into a frame; used by the fuzz target and tests
/// to produce frames of any type.
pub fn encode_frame_data_into(
    data: &[u8],
    mode: ApiMode,
    out: &mut Vec<u8>,
) -> Result<(), LinkError> {
    if data.is_empty() || data.len() > MAX_LENGTH_FIELD {
        return Err(LinkError::FrameTooLong {
            len: data.len(),
            max: MAX_LENGTH_FIELD,
        });
    }
    out.reserve(data.len() + 4 + data.len() / 8);
    out.push(START_DELIMITER);
    let len = (data.len() as u16).to_be_bytes();
    push_escaped(out, len[0], mode);
    push_escaped(out, len[1], mode);
    for &b in data {
        push_escaped(out, b, mode);
    }
    push_escaped(out, checksum(data), mode);
    Ok(())
}
