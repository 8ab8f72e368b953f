//! An MJPEG stream is a sequence of JPEG images: a file of concatenated JPEGs, `ffmpeg -f
//! mjpeg -` on a pipe, or an HTTP `multipart/x-mixed-replace` body. The splitter finds each
//! image between its start-of-image (`FF D8`) and end-of-image (`FF D9`) markers and skips
//! whatever lies between them (multipart headers), so it reads all three. Inside the
//! entropy-coded data a literal `FF` is always followed by `00` and restart markers are
//! `FF D0`-`FF D7`, so `FF D9` only occurs at the end.

use std::io::Read;

use crate::TrackError;

/// Splits a byte stream into JPEG images.
#[derive(Debug)]
pub struct MjpegSplitter<R: Read> {
    reader: R,
    buf: Vec<u8>,
    start: usize,
    eof: bool,
    name: String,
    /// Largest image accepted, bytes (a stream without markers must not grow forever).
    max_bytes: usize,
}

impl<R: Read> MjpegSplitter<R> {
    /// A splitter over `reader`; `name` appears in errors.
    pub fn new(reader: R, name: impl Into<String>) -> Self {
        MjpegSplitter {
            reader,
            buf: Vec::with_capacity(1 << 16),
            start: 0,
            eof: false,
            name: name.into(),
            max_bytes: 32 << 20,
        }
    }

    /// The next JPEG's bytes, `None` at the end of the stream. A truncated last image is an
    /// error.
    pub fn next_jpeg(&mut self) -> Result<Option<Vec<u8>>, TrackError> {
        loop {
            if let Some(soi) = find(&self.buf[self.start..], &[0xFF, 0xD8]) {
                let s = self.start + soi;
                if let Some(eoi) = find(&self.buf[s + 2..], &[0xFF, 0xD9]) {
                    let e = s + 2 + eoi + 2;
                    let jpeg = self.buf[s..e].to_vec();
                    self.start = e;
                    if self.start > (1 << 20) {
                        self.buf.drain(..self.start);
                        self.start = 0;
                    }
                    return Ok(Some(jpeg));
                }
            } else if self.buf.len() > self.start + 1 {
                // No start marker: drop what cannot begin one.
                self.start = self.buf.len() - 1;
            }
            if self.eof {
                let rest = self.buf.len() - self.start;
                if find(&self.buf[self.start..], &[0xFF, 0xD8]).is_some() {
                    return Err(TrackError::Decode {
                        frame: format!("{} (last image)", self.name),
                        reason: format!("truncated JPEG: {rest} bytes without an end marker"),
                    });
                }
                return Ok(None);
            }
            if self.buf.len() - self.start > self.max_bytes {
                return Err(TrackError::Decode {
                    frame: self.name.clone(),
                    reason: format!(
                        "no JPEG end marker in {} bytes: not an MJPEG stream",
                        self.max_bytes
                    ),
                });
            }
            let mut chunk = [0u8; 1 << 15];
            match self.reader.read(&mut chunk) {
                Ok(0) => self.eof = true,
                Ok(n) => self.buf.extend_from_slice(&chunk[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => {
                    return Err(TrackError::Io {
                        what: self.name.clone(),
                        source: e,
                    })
                }
            }
        }
    }
}

fn find(hay: &[u8], needle: &[u8; 2]) -> Option<usize> {
    hay.windows(2).position(|w| w == needle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_concatenated_and_multipart_streams() {
        let a = [0xFF, 0xD8, 1, 2, 0xFF, 0x00, 3, 0xFF, 0xD9];
        let b = [0xFF, 0xD8, 9, 0xFF, 0xD9];
        let mut s = Vec::new();
        s.extend_from_slice(b"--frame\r\nContent-Type: image/jpeg\r\n\r\n");
        s.extend_from_slice(&a);
        s.extend_from_slice(b"\r\n--frame\r\n\r\n");
        s.extend_from_slice(&b);
        let mut sp = MjpegSplitter::new(&s[..], "cam.mjpeg");
        assert_eq!(sp.next_jpeg().unwrap().unwrap(), a);
        assert_eq!(sp.next_jpeg().unwrap().unwrap(), b);
        assert!(sp.next_jpeg().unwrap().is_none());
        let cut = [0xFF, 0xD8, 1, 2];
        let e = MjpegSplitter::new(&cut[..], "cut.mjpeg")
            .next_jpeg()
            .unwrap_err();
        assert!(e.to_string().contains("truncated JPEG"), "{e}");
    }
}
