//! The serial-port transport (`serialport`, built without libudev).
//!
//! A read that times out is "no data yet" (`Ok(0)`). Any other read or write failure, and a
//! read of zero bytes after the port reported data (end of file: the other side of a
//! pseudo-terminal closed, a USB adapter vanished), means the port is gone:
//! [`LinkError::Disconnected`], so the drive loop stops the vehicle and reopens the port with
//! backoff.

use std::io::{self, Read, Write};
use std::time::Duration;

use serialport::SerialPort;

use super::{Connector, Transport};
use crate::error::LinkError;

/// How to open a serial port.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SerialConfig {
    /// Device path, e.g. `/dev/ttyUSB0` or a `/dev/pts/N` from `ipmc emulate --pty`.
    pub path: String,
    /// Baud rate; XBee radios ship at 9600.
    pub baud: u32,
    /// How long one read waits for data (default 10 ms, which paces the drive loop).
    pub read_timeout: Duration,
    /// How long one write may wait for the port (default 200 ms).
    pub write_timeout: Duration,
}

impl SerialConfig {
    /// A configuration with the default timeouts.
    pub fn new(path: impl Into<String>, baud: u32) -> Self {
        SerialConfig {
            path: path.into(),
            baud,
            read_timeout: Duration::from_millis(10),
            write_timeout: Duration::from_millis(200),
        }
    }
}

/// A serial port as a [`Transport`].
pub struct SerialTransport {
    port: Box<dyn SerialPort>,
    name: String,
    read_timeout: Duration,
    write_timeout: Duration,
}

impl std::fmt::Debug for SerialTransport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SerialTransport")
            .field("name", &self.name)
            .finish()
    }
}

/// Names of the serial ports the system lists (for error messages).
pub fn available_port_names() -> Vec<String> {
    serialport::available_ports()
        .map(|ports| ports.into_iter().map(|p| p.port_name).collect())
        .unwrap_or_default()
}

fn open_error(config: &SerialConfig, err: &serialport::Error) -> LinkError {
    let hint = match err.kind() {
        serialport::ErrorKind::NoDevice => "no such device".to_string(),
        serialport::ErrorKind::Io(io::ErrorKind::NotFound) => "no such device".to_string(),
        serialport::ErrorKind::Io(io::ErrorKind::PermissionDenied) => {
            "permission denied; add yourself to the `dialout` group (`sudo usermod -aG dialout $USER`, then log in again)".to_string()
        }
        _ => err.to_string(),
    };
    let detail = if hint == "no such device" {
        let ports = available_port_names();
        if ports.is_empty() {
            format!(
                "{} ({err}); no serial ports are present: is the XBee adapter plugged in? For a test without hardware run `ipmc emulate --pty` and use the path it prints",
                hint
            )
        } else {
            format!("{} ({err}); ports present: {}", hint, ports.join(", "))
        }
    } else {
        hint
    };
    LinkError::PortOpen {
        port: config.path.clone(),
        baud: config.baud,
        reason: detail,
    }
}

impl SerialTransport {
    /// Opens the port at `config.baud`, 8N1, no flow control.
    pub fn open(config: &SerialConfig) -> Result<Self, LinkError> {
        if config.baud == 0 {
            return Err(LinkError::Config {
                field: "baud",
                value: "0".into(),
                reason: "the baud rate must be positive; XBee radios ship at 9600".into(),
            });
        }
        let port = serialport::new(&config.path, config.baud)
            .timeout(config.read_timeout)
            .open()
            .map_err(|e| open_error(config, &e))?;
        Ok(SerialTransport {
            port,
            name: config.path.clone(),
            read_timeout: config.read_timeout,
            write_timeout: config.write_timeout,
        })
    }

    /// Wraps a port opened elsewhere (e.g. one end of `TTYPort::pair()`).
    pub fn from_port(
        port: Box<dyn SerialPort>,
        name: impl Into<String>,
        read_timeout: Duration,
    ) -> Self {
        let mut t = SerialTransport {
            port,
            name: name.into(),
            read_timeout,
            write_timeout: Duration::from_millis(200),
        };
        let _ = t.port.set_timeout(read_timeout);
        t
    }

    /// How long one write may wait for the port; a write that cannot finish in time loses its
    /// bytes and reports [`LinkError::Io`] (an emulator whose peer is not reading should not
    /// stall on it).
    pub fn set_write_timeout(&mut self, timeout: Duration) {
        self.write_timeout = timeout;
    }

    fn disconnected(&self, err: &io::Error) -> LinkError {
        LinkError::Disconnected {
            port: self.name.clone(),
            reason: err.to_string(),
        }
    }
}

impl Transport for SerialTransport {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, LinkError> {
        match self.port.read(buf) {
            Ok(0) => Err(LinkError::Disconnected {
                port: self.name.clone(),
                reason: "end of file (the other side closed the port)".into(),
            }),
            Ok(n) => Ok(n),
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::TimedOut
                        | io::ErrorKind::WouldBlock
                        | io::ErrorKind::Interrupted
                ) =>
            {
                Ok(0)
            }
            Err(e) => Err(self.disconnected(&e)),
        }
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        let _ = self.port.set_timeout(self.write_timeout);
        let result = self.port.write_all(bytes);
        let _ = self.port.set_timeout(self.read_timeout);
        match result {
            Ok(()) => Ok(()),
            // A write that times out is flow control holding us back (or nobody reading a
            // pseudo-terminal); the frame is lost but the port is still there.
            Err(e) if e.kind() == io::ErrorKind::TimedOut => Err(LinkError::Io {
                port: self.name.clone(),
                source: e,
            }),
            Err(e) => Err(self.disconnected(&e)),
        }
    }

    fn name(&self) -> String {
        self.name.clone()
    }
}

/// Opens a [`SerialConfig`]'s port, again after every disconnect.
#[derive(Debug, Clone)]
pub struct SerialConnector {
    config: SerialConfig,
}

impl SerialConnector {
    /// A connector for `config`.
    pub fn new(config: SerialConfig) -> Self {
        SerialConnector { config }
    }
}

impl Connector for SerialConnector {
    type Transport = SerialTransport;

    fn connect(&mut self) -> Result<SerialTransport, LinkError> {
        SerialTransport::open(&self.config)
    }

    fn name(&self) -> String {
        self.config.path.clone()
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn pty_pair_round_trip_and_hangup() {
        let (master, slave) = serialport::TTYPort::pair().expect("pseudo-terminal pair");
        let slave_name = slave.name().unwrap_or_default();
        let mut pc = SerialTransport::open(&SerialConfig::new(&slave_name, 9600)).unwrap();
        let mut vehicle =
            SerialTransport::from_port(Box::new(master), "master", Duration::from_millis(10));
        pc.write_all(b"\x7e\x00\x01").unwrap();
        let mut buf = [0u8; 8];
        let mut got = Vec::new();
        for _ in 0..50 {
            let n = vehicle.read(&mut buf).unwrap();
            got.extend_from_slice(&buf[..n]);
            if got.len() >= 3 {
                break;
            }
        }
        assert_eq!(got, b"\x7e\x00\x01");
        // No data: a timeout, reported as zero bytes.
        assert_eq!(pc.read(&mut buf).unwrap(), 0);
        // The emulator side going away is a disconnect, not a panic or a hang.
        drop(vehicle);
        drop(slave);
        let mut lost = false;
        for _ in 0..50 {
            if let Err(e) = pc.read(&mut buf) {
                assert!(e.is_disconnect(), "{e}");
                lost = true;
                break;
            }
        }
        assert!(lost, "hang-up not detected");
    }

    #[test]
    fn missing_port_is_a_clear_error() {
        let err =
            SerialTransport::open(&SerialConfig::new("/dev/ipmc-no-such-port", 9600)).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("/dev/ipmc-no-such-port"), "{text}");
        assert!(text.contains("9600"), "{text}");
    }
}
