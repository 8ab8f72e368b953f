//! The XBee API frame checksum.
//!
//! Digi defines it over the frame data only (frame type byte up to the last data byte, before
//! any escaping): `checksum = 0xFF - (sum of frame data & 0xFF)`. A receiver adds the frame
//! data and the checksum; the low byte of the sum must be `0xFF`.

/// The checksum byte for `frame_data`.
pub fn checksum(frame_data: &[u8]) -> u8 {
    0xFF - frame_data.iter().fold(0u8, |acc, b| acc.wrapping_add(*b))
}

/// Whether `checksum` is the right checksum for `frame_data`.
pub fn verify_checksum(frame_data: &[u8], checksum: u8) -> bool {
    frame_data
        .iter()
        .fold(checksum, |acc, b| acc.wrapping_add(*b))
        == 0xFF
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_at_command_checksum() {
        // Digi's AT command NI example: 7E 00 04 08 01 4E 49 5F.
        assert_eq!(checksum(&[0x08, 0x01, 0x4E, 0x49]), 0x5F);
        assert!(verify_checksum(&[0x08, 0x01, 0x4E, 0x49], 0x5F));
        assert!(!verify_checksum(&[0x08, 0x01, 0x4E, 0x49], 0x5E));
    }

    #[test]
    fn published_transmit_status_checksum() {
        // 7E 00 07 8B 01 7D 84 00 00 01 71.
        assert_eq!(checksum(&[0x8B, 0x01, 0x7D, 0x84, 0x00, 0x00, 0x01]), 0x71);
    }

    #[test]
    fn empty_and_wrapping_sums() {
        assert_eq!(checksum(&[]), 0xFF);
        assert_eq!(checksum(&[0xFF]), 0x00);
        assert_eq!(checksum(&[0x80, 0x80]), 0xFF);
    }
}
