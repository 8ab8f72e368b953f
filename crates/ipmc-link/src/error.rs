//! The one error type of `ipmc-link`.
//!
//! Corrupted bytes on the radio link are not errors: the decoders drop them and count them in
//! their statistics. Errors are what a caller must act on: a frame that cannot be encoded, a
//! payload that is not a valid protocol message, a setpoint outside the limits, a serial port
//! that cannot be opened or has disappeared.

use std::io;

/// Errors of the radio link, the vehicle protocol and the transports.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// A frame's data is longer than the length field or the configured bound allows.
    #[error("XBee frame data of {len} bytes exceeds the limit of {max} bytes")]
    FrameTooLong {
        /// Length of the frame data (frame type byte included).
        len: usize,
        /// The bound that was exceeded.
        max: usize,
    },

    /// A frame with a valid checksum whose contents do not fit its frame type.
    #[error("malformed XBee frame of type 0x{frame_type:02X} ({len} bytes): {reason}")]
    MalformedFrame {
        /// The API frame type byte.
        frame_type: u8,
        /// Length of the frame data.
        len: usize,
        /// What is wrong with it.
        reason: &'static str,
    },

    /// A transparent-mode payload is longer than the framing allows.
    #[error("transparent-mode payload of {len} bytes exceeds the limit of {max} bytes")]
    PayloadTooLong {
        /// Payload length in bytes.
        len: usize,
        /// The bound that was exceeded.
        max: usize,
    },

    /// A radio payload that is not a valid message of the ipmc vehicle protocol.
    #[error("invalid vehicle protocol message: {reason} (payload {payload_hex})")]
    Protocol {
        /// What is wrong with it.
        reason: String,
        /// The payload, in hex, for the log.
        payload_hex: String,
    },

    /// The message was written by a newer or older version of the vehicle protocol.
    #[error("vehicle protocol version {found} is not supported (this build speaks version {supported}); update the firmware or ipmc so both speak the same version")]
    UnsupportedVersion {
        /// The version byte found in the message.
        found: u8,
        /// The version this build implements.
        supported: u8,
    },

    /// A value that cannot be represented in the protocol's bounded encoding.
    #[error("{field} = {value} is outside the encodable range {min} ..= {max} {unit}")]
    OutOfRange {
        /// Name of the quantity (`amplitude_v`, `frequency_hz`, ...).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// Smallest encodable value.
        min: f64,
        /// Largest encodable value.
        max: f64,
        /// Unit of the value.
        unit: &'static str,
    },

    /// A setpoint violating the configured drive limits; nothing was sent.
    #[error("setpoint rejected: {field} = {value:.3} {unit} exceeds the limit {limit:.3} {unit}; {hint}")]
    LimitViolation {
        /// The offending quantity.
        field: &'static str,
        /// Its requested value.
        value: f64,
        /// The limit it violates.
        limit: f64,
        /// Unit of both.
        unit: &'static str,
        /// How to fix it.
        hint: &'static str,
    },

    /// An invalid configuration value (negative timeout, limit above the IPMC rating, ...).
    #[error("invalid link configuration: {field} = {value}: {reason}")]
    Config {
        /// The configuration field.
        field: &'static str,
        /// Its value, as text.
        value: String,
        /// Why it is invalid and what to use instead.
        reason: String,
    },

    /// The serial port could not be opened.
    #[error("cannot open serial port {port} at {baud} baud: {reason}")]
    PortOpen {
        /// Device path.
        port: String,
        /// Requested baud rate.
        baud: u32,
        /// The operating system's reason and a hint.
        reason: String,
    },

    /// The port disappeared (USB unplugged, emulator stopped, pseudo-terminal closed).
    #[error("serial port {port} disconnected: {reason}")]
    Disconnected {
        /// Device path or name of the transport.
        port: String,
        /// The operating system's reason.
        reason: String,
    },

    /// Any other I/O failure on a transport.
    #[error("I/O error on {port}: {source}")]
    Io {
        /// Device path or name of the transport.
        port: String,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
}

impl LinkError {
    /// Whether the error means the transport is gone and must be reopened.
    pub fn is_disconnect(&self) -> bool {
        matches!(self, LinkError::Disconnected { .. })
    }
}

/// Formats bytes as space-separated upper-case hex, the way Digi's tools show frames.
pub fn hex(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len() * 3);
    for (k, b) in bytes.iter().enumerate() {
        if k > 0 {
            s.push(' ');
        }
        s.push_str(&format!("{b:02X}"));
    }
    s
}
