//! API operating modes (Digi's `AP` parameter) and the byte escaping of API mode 2.
//!
//! In API mode 2 every byte after the start delimiter, length and checksum included, that is
//! `0x7E` (start delimiter), `0x7D` (escape), `0x11` (XON) or `0x13` (XOFF) is sent as `0x7D`
//! followed by the byte XOR `0x20`. The checksum is computed on the unescaped frame data. The
//! gain is that an unescaped `0x7E` can only ever be a start delimiter, so a receiver
//! resynchronises at the very next frame after any corruption.

/// The start delimiter of every API frame.
pub const START_DELIMITER: u8 = 0x7E;
/// The escape byte of API mode 2.
pub const ESCAPE: u8 = 0x7D;
/// The software flow control byte XON.
pub const XON: u8 = 0x11;
/// The software flow control byte XOFF.
pub const XOFF: u8 = 0x13;
/// What an escaped byte is XORed with.
pub const ESCAPE_XOR: u8 = 0x20;

/// The radio's API mode (`ATAP`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum ApiMode {
    /// `AP = 1`: API frames without escaping.
    Unescaped,
    /// `AP = 2`: API frames with the four special bytes escaped.
    Escaped,
}

impl ApiMode {
    /// The value of the radio's `AP` parameter for this mode.
    pub fn ap_parameter(self) -> u8 {
        match self {
            ApiMode::Unescaped => 1,
            ApiMode::Escaped => 2,
        }
    }
}

/// Whether `byte` must be escaped in API mode 2.
pub fn needs_escape(byte: u8) -> bool {
    matches!(byte, START_DELIMITER | ESCAPE | XON | XOFF)
}

/// Appends `byte` to `out`, escaped if `mode` requires it.
pub fn push_escaped(out: &mut Vec<u8>, byte: u8, mode: ApiMode) {
    if mode == ApiMode::Escaped && needs_escape(byte) {
        out.push(ESCAPE);
        out.push(byte ^ ESCAPE_XOR);
    } else {
        out.push(byte);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_exactly_the_four_special_bytes() {
        for b in 0..=255u8 {
            let mut out = Vec::new();
            push_escaped(&mut out, b, ApiMode::Escaped);
            if [0x7E, 0x7D, 0x11, 0x13].contains(&b) {
                assert_eq!(out, vec![0x7D, b ^ 0x20]);
            } else {
                assert_eq!(out, vec![b]);
            }
            let mut raw = Vec::new();
            push_escaped(&mut raw, b, ApiMode::Unescaped);
            assert_eq!(raw, vec![b]);
        }
    }
}
