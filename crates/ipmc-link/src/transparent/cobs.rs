//! Consistent Overhead Byte Stuffing (Cheshire and Baker, 1999).
//!
//! COBS rewrites a block so that it contains no `0x00` byte, at a cost of one byte per 254, so
//! `0x00` can delimit frames unambiguously: a receiver that lost sync recovers at the next
//! `0x00`. Each code byte `c` (1 ..= 255) announces `c - 1` literal non-zero bytes followed by an
//! implicit zero, except that a code of 255 has no implicit zero and the final group's zero is
//! dropped.

/// COBS-encodes `data`, appending to `out` (no delimiter).
pub fn cobs_encode_into(data: &[u8], out: &mut Vec<u8>) {
    let mut code_at = out.len();
    out.push(0);
    let mut code: u8 = 1;
    for &b in data {
        if b == 0 {
            out[code_at] = code;
            code_at = out.len();
            out.push(0);
            code = 1;
        } else {
            out.push(b);
            code += 1;
            if code == 0xFF {
                out[code_at] = code;
                code_at = out.len();
                out.push(0);
                code = 1;
            }
        }
    }
    out[code_at] = code;
}

/// Decodes a COBS block (no delimiter); `None` if it is not valid COBS.
pub fn cobs_decode(block: &[u8]) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(block.len());
    let mut k = 0;
    while k < block.len() {
        let code = block[k];
        if code == 0 {
            return None;
        }
        let n = usize::from(code) - 1;
        let end = k + 1 + n;
        if end > block.len() {
            return None;
        }
        let literal = &block[k + 1..end];
        if literal.contains(&0) {
            return None;
        }
        out.extend_from_slice(literal);
        k = end;
        if code != 0xFF && k < block.len() {
            out.push(0);
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn enc(data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        cobs_encode_into(data, &mut out);
        out
    }

    #[test]
    fn published_examples() {
        // Examples from the COBS paper and its common references.
        assert_eq!(enc(&[0x00]), vec![0x01, 0x01]);
        assert_eq!(enc(&[0x00, 0x00]), vec![0x01, 0x01, 0x01]);
        assert_eq!(
            enc(&[0x11, 0x22, 0x00, 0x33]),
            vec![0x03, 0x11, 0x22, 0x02, 0x33]
        );
        assert_eq!(
            enc(&[0x11, 0x22, 0x33, 0x44]),
            vec![0x05, 0x11, 0x22, 0x33, 0x44]
        );
        assert_eq!(
            enc(&[0x11, 0x00, 0x00, 0x00]),
            vec![0x02, 0x11, 0x01, 0x01, 0x01]
        );
        assert_eq!(enc(&[]), vec![0x01]);
    }

    #[test]
    fn round_trip_long_runs() {
        for len in [0usize, 1, 253, 254, 255, 256, 508, 600] {
            let data: Vec<u8> = (0..len).map(|k| (k % 255 + 1) as u8).collect();
            let e = enc(&data);
            assert!(!e.contains(&0));
            assert_eq!(cobs_decode(&e).unwrap(), data, "len {len}");
            let mut zeros = data.clone();
            for k in (0..zeros.len()).step_by(7) {
                zeros[k] = 0;
            }
            assert_eq!(
                cobs_decode(&enc(&zeros)).unwrap(),
                zeros,
                "len {len} with zeros"
            );
        }
    }

    #[test]
    fn invalid_blocks() {
        assert_eq!(cobs_decode(&[0x05, 0x11]), None);
        assert_eq!(cobs_decode(&[0x00]), None);
        assert_eq!(cobs_decode(&[0x03, 0x11, 0x00]), None);
    }
}
