//! CRC-16/CCITT-FALSE (polynomial 0x1021, initial value 0xFFFF, no reflection, no final XOR).
//!
//! Chosen because the AVR C library ships it (`_crc_ccitt_update` is its reflected sibling;
//! this variant is the common bitwise loop below) and because it detects every burst error up
//! to 16 bits, which is what a corrupted UART byte or two look like.

/// CRC-16/CCITT-FALSE of `bytes`.
pub fn crc16_ccitt(bytes: &[u8]) -> u16 {
    let mut crc: u16 = 0xFFFF;
    for &b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_check_value() {
        // The catalogue check value of CRC-16/CCITT-FALSE for the ASCII digits 1..9.
        assert_eq!(crc16_ccitt(b"123456789"), 0x29B1);
        assert_eq!(crc16_ccitt(b""), 0xFFFF);
    }
}
