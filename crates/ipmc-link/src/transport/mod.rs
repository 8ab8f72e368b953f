//! Byte transports: the [`Transport`] trait, the serial port, an in-memory fake pair for tests
//! and a fault-injecting wrapper.

mod fake;
mod faults;
mod serial;

pub use fake::{fake_pair, FakeConnector, FakeControl, FakeTransport};
pub use faults::{FaultConfig, FaultCounters, FaultInjector, FaultyTransport, SplitMix64};
pub use serial::{available_port_names, SerialConfig, SerialConnector, SerialTransport};

use crate::error::LinkError;

/// A bidirectional byte stream to the local radio.
///
/// `read` waits at most the transport's own timeout and returns `Ok(0)` when no byte arrived:
/// "no data yet" is not an error. [`LinkError::Disconnected`] means the port is gone and must
/// be reopened through a [`Connector`].
pub trait Transport: Send {
    /// Reads whatever arrived, up to `buf.len()` bytes; `Ok(0)` if nothing arrived in time.
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, LinkError>;
    /// Writes all of `bytes`.
    fn write_all(&mut self, bytes: &[u8]) -> Result<(), LinkError>;
    /// The port name for messages and logs.
    fn name(&self) -> String;
    /// Discards the bytes that were waiting before this run opened the port (frames the
    /// vehicle sent while nobody listened, with an earlier run's sequence numbers);
    /// returns how many. The default reads until nothing is left.
    fn discard_input(&mut self) -> Result<usize, LinkError> {
        let mut buf = [0u8; 256];
        let mut total = 0;
        // Bounded, so a port that never stops talking cannot hold the run at its start.
        for _ in 0..256 {
            let n = self.read(&mut buf)?;
            if n == 0 {
                break;
            }
            total += n;
        }
        Ok(total)
    }
}

impl<T: Transport + ?Sized> Transport for Box<T> {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, LinkError> {
        (**self).read(buf)
    }
    fn write_all(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        (**self).write_all(bytes)
    }
    fn name(&self) -> String {
        (**self).name()
    }
    fn discard_input(&mut self) -> Result<usize, LinkError> {
        (**self).discard_input()
    }
}

/// Opens (and reopens, after a disconnect) a transport.
pub trait Connector {
    /// The transport it opens.
    type Transport: Transport;
    /// Tries once to open the transport.
    fn connect(&mut self) -> Result<Self::Transport, LinkError>;
    /// The port name for messages and logs.
    fn name(&self) -> String;
}
