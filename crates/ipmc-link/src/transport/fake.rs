//! An in-memory transport pair for hardware-free tests, after probe-rs's fake probe.
//!
//! The two ends share one state behind a mutex: bytes written at one end are read at the other,
//! through a [`FaultInjector`] per direction. A [`FakeControl`] handle stalls the link (the
//! radio is out of range: bytes are lost), disconnects it (the USB cable is pulled: every
//! operation fails with [`LinkError::Disconnected`]) and decides whether a [`FakeConnector`] may
//! reopen it. Reads never block, so tests driven by a manual clock run instantly.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard};

use super::faults::{FaultConfig, FaultCounters, FaultInjector};
use super::{Connector, Transport};
use crate::error::LinkError;

#[derive(Debug)]
struct Pipe {
    queue: VecDeque<u8>,
    faults: FaultInjector,
}

#[derive(Debug)]
struct Shared {
    /// Index 0 carries bytes from end A to end B, index 1 from B to A.
    pipes: [Pipe; 2],
    stalled: bool,
    disconnected: bool,
    connectable: bool,
    /// Incremented on each reconnect so stale handles stay disconnected.
    generation: u64,
    name: String,
}

/// One end of a fake link.
#[derive(Debug)]
pub struct FakeTransport {
    shared: Arc<Mutex<Shared>>,
    side: usize,
    generation: u64,
}

/// Controls a fake link from a test.
#[derive(Debug, Clone)]
pub struct FakeControl {
    shared: Arc<Mutex<Shared>>,
}

/// Reopens end A of a fake link after a disconnect, if the control allows it.
#[derive(Debug, Clone)]
pub struct FakeConnector {
    shared: Arc<Mutex<Shared>>,
}

fn lock(shared: &Arc<Mutex<Shared>>) -> MutexGuard<'_, Shared> {
    // A panic in another test thread must not turn into a second panic here.
    shared
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A connected pair of fake transports (end A, end B), a control handle and a connector that
/// reopens end A. `a_to_b` and `b_to_a` are the faults of each direction.
pub fn fake_pair(
    name: &str,
    a_to_b: FaultConfig,
    b_to_a: FaultConfig,
    seed: u64,
) -> (FakeTransport, FakeTransport, FakeControl, FakeConnector) {
    let shared = Arc::new(Mutex::new(Shared {
        pipes: [
            Pipe {
                queue: VecDeque::new(),
                faults: FaultInjector::new(a_to_b, seed),
            },
            Pipe {
                queue: VecDeque::new(),
                faults: FaultInjector::new(b_to_a, seed.wrapping_add(1)),
            },
        ],
        stalled: false,
        disconnected: false,
        connectable: true,
        generation: 0,
        name: name.to_string(),
    }));
    (
        FakeTransport {
            shared: shared.clone(),
            side: 0,
            generation: 0,
        },
        FakeTransport {
            shared: shared.clone(),
            side: 1,
            generation: 0,
        },
        FakeControl {
            shared: shared.clone(),
        },
        FakeConnector { shared },
    )
}

impl FakeControl {
    /// Stalls or resumes the link; while stalled all bytes are lost.
    pub fn set_stalled(&self, stalled: bool) {
        lock(&self.shared).stalled = stalled;
    }

    /// Pulls the cable: both ends fail with `Disconnected` until a reconnect.
    pub fn disconnect(&self) {
        let mut s = lock(&self.shared);
        s.disconnected = true;
        s.pipes[0].queue.clear();
        s.pipes[1].queue.clear();
    }

    /// Whether the connector may reopen the link (the cable is plugged back in).
    pub fn set_connectable(&self, connectable: bool) {
        lock(&self.shared).connectable = connectable;
    }

    /// Changes the faults of direction A -> B (`0`) or B -> A (`1`).
    pub fn set_faults(&self, direction: usize, config: FaultConfig) {
        lock(&self.shared).pipes[direction.min(1)]
            .faults
            .set_config(config);
    }

    /// Faults injected into direction A -> B (`0`) or B -> A (`1`).
    pub fn counters(&self, direction: usize) -> FaultCounters {
        lock(&self.shared).pipes[direction.min(1)].faults.counters()
    }

    /// A fresh handle on end B (the peer) after a reconnect.
    pub fn reopen_b(&self) -> FakeTransport {
        let s = lock(&self.shared);
        FakeTransport {
            shared: self.shared.clone(),
            side: 1,
            generation: s.generation,
        }
    }
}

impl FakeTransport {
    fn check(&self, s: &Shared) -> Result<(), LinkError> {
        if s.disconnected || s.generation != self.generation {
            Err(LinkError::Disconnected {
                port: s.name.clone(),
                reason: "fake link disconnected".into(),
            })
        } else {
            Ok(())
        }
    }
}

impl Transport for FakeTransport {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, LinkError> {
        let mut s = lock(&self.shared);
        self.check(&s)?;
        let pipe = &mut s.pipes[1 - self.side];
        let n = buf.len().min(pipe.queue.len());
        for (k, b) in pipe.queue.drain(..n).enumerate() {
            buf[k] = b;
        }
        Ok(n)
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        let mut s = lock(&self.shared);
        self.check(&s)?;
        let stalled = s.stalled;
        let pipe = &mut s.pipes[self.side];
        if stalled {
            pipe.faults.count_stalled(bytes.len());
            return Ok(());
        }
        if pipe.faults.drop_write(bytes.len()) {
            return Ok(());
        }
        let mut copy = bytes.to_vec();
        pipe.faults.corrupt(&mut copy);
        pipe.queue.extend(copy);
        Ok(())
    }

    fn name(&self) -> String {
        lock(&self.shared).name.clone()
    }
}

impl Connector for FakeConnector {
    type Transport = FakeTransport;

    fn connect(&mut self) -> Result<FakeTransport, LinkError> {
        let mut s = lock(&self.shared);
        if !s.disconnected {
            // Opening a link that is up hands out another end A, like reopening a port.
            return Ok(FakeTransport {
                shared: self.shared.clone(),
                side: 0,
                generation: s.generation,
            });
        }
        if !s.connectable {
            return Err(LinkError::PortOpen {
                port: s.name.clone(),
                baud: 0,
                reason: "fake port is unplugged".into(),
            });
        }
        s.disconnected = false;
        s.generation += 1;
        Ok(FakeTransport {
            shared: self.shared.clone(),
            side: 0,
            generation: s.generation,
        })
    }

    fn name(&self) -> String {
        lock(&self.shared).name.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_cross_and_faults_apply() {
        let (mut a, mut b, control, mut connector) =
            fake_pair("fake0", FaultConfig::NONE, FaultConfig::NONE, 1);
        a.write_all(b"hello").unwrap();
        let mut buf = [0u8; 16];
        assert_eq!(b.read(&mut buf).unwrap(), 5);
        assert_eq!(&buf[..5], b"hello");
        assert_eq!(b.read(&mut buf).unwrap(), 0);

        control.set_stalled(true);
        a.write_all(b"lost").unwrap();
        control.set_stalled(false);
        assert_eq!(b.read(&mut buf).unwrap(), 0);
        assert_eq!(control.counters(0).bytes_dropped, 4);

        control.disconnect();
        assert!(a.write_all(b"x").unwrap_err().is_disconnect());
        assert!(b.read(&mut buf).unwrap_err().is_disconnect());
        control.set_connectable(false);
        assert!(connector.connect().is_err());
        control.set_connectable(true);
        let mut a2 = connector.connect().unwrap();
        let mut b2 = control.reopen_b();
        assert!(a.write_all(b"x").unwrap_err().is_disconnect());
        a2.write_all(b"again").unwrap();
        assert_eq!(b2.read(&mut buf).unwrap(), 5);
    }
}
