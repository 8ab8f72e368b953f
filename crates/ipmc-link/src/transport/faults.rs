//! Fault injection for hardware-free tests: corrupted bytes, dropped writes, stalls.
//!
//! The faults are the ones a tank experiment sees: a noisy UART or a marginal RF link flips
//! bits; a packet lost in the air drops a whole frame (each write of the drive loop carries one
//! frame); a vehicle behind the tank wall stalls the link for a while. The random source is a
//! seeded SplitMix64 so every failing test can be replayed.

use super::Transport;
use crate::error::LinkError;

/// A small, seedable, dependency-free random generator (SplitMix64, Steele et al. 2014).
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A standard normal number (Box-Muller).
    pub fn next_gaussian(&mut self) -> f64 {
        let u1 = self.next_f64().max(1e-300);
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Rates of injected faults in one direction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FaultConfig {
    /// Probability that any one byte is corrupted (one to eight bits flipped); default 0.
    pub corrupt_byte_rate: f64,
    /// Probability that a whole write (one frame) is dropped; default 0.
    pub drop_write_rate: f64,
}

impl FaultConfig {
    /// No faults.
    pub const NONE: FaultConfig = FaultConfig {
        corrupt_byte_rate: 0.0,
        drop_write_rate: 0.0,
    };

    /// Whether any fault is configured.
    pub fn is_active(&self) -> bool {
        self.corrupt_byte_rate > 0.0 || self.drop_write_rate > 0.0
    }
}

/// Counts of injected faults.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct FaultCounters {
    /// Bytes corrupted.
    pub bytes_corrupted: u64,
    /// Writes dropped whole.
    pub writes_dropped: u64,
    /// Bytes dropped with them or during a stall.
    pub bytes_dropped: u64,
}

/// Applies a [`FaultConfig`] to byte buffers.
#[derive(Debug, Clone)]
pub struct FaultInjector {
    config: FaultConfig,
    rng: SplitMix64,
    counters: FaultCounters,
}

impl FaultInjector {
    /// An injector with `config`, seeded with `seed`.
    pub fn new(config: FaultConfig, seed: u64) -> Self {
        FaultInjector {
            config,
            rng: SplitMix64::new(seed),
            counters: FaultCounters::default(),
        }
    }

    /// Replaces the configuration.
    pub fn set_config(&mut self, config: FaultConfig) {
        self.config = config;
    }

    /// What was injected so far.
    pub fn counters(&self) -> FaultCounters {
        self.counters
    }

    /// Flips bits in each byte of `bytes` with the corruption rate.
    pub fn corrupt(&mut self, bytes: &mut [u8]) {
        if self.config.corrupt_byte_rate <= 0.0 {
            return;
        }
        for b in bytes.iter_mut() {
            if self.rng.next_f64() < self.config.corrupt_byte_rate {
                let mask = (self.rng.next_u64() % 255 + 1) as u8;
                *b ^= mask;
                self.counters.bytes_corrupted += 1;
            }
        }
    }

    /// Decides whether a whole write is dropped (counting it if so).
    pub fn drop_write(&mut self, len: usize) -> bool {
        if self.config.drop_write_rate > 0.0 && self.rng.next_f64() < self.config.drop_write_rate {
            self.counters.writes_dropped += 1;
            self.counters.bytes_dropped += len as u64;
            true
        } else {
            false
        }
    }

    /// Counts bytes lost to a stall.
    pub fn count_stalled(&mut self, len: usize) {
        self.counters.bytes_dropped += len as u64;
    }
}

/// Wraps a transport, injecting faults into what it writes and what it reads.
#[derive(Debug)]
pub struct FaultyTransport<T> {
    inner: T,
    outgoing: FaultInjector,
    incoming: FaultInjector,
    stalled: bool,
}

impl<T: Transport> FaultyTransport<T> {
    /// Wraps `inner` with faults on writes (`outgoing`) and reads (`incoming`).
    pub fn new(inner: T, outgoing: FaultConfig, incoming: FaultConfig, seed: u64) -> Self {
        FaultyTransport {
            inner,
            outgoing: FaultInjector::new(outgoing, seed),
            incoming: FaultInjector::new(incoming, seed ^ 0x5DEE_CE66_D1CE_5EED),
            stalled: false,
        }
    }

    /// While stalled, everything written and everything read is lost, like a radio out of
    /// range.
    pub fn set_stalled(&mut self, stalled: bool) {
        self.stalled = stalled;
    }

    /// Faults injected into writes and into reads.
    pub fn counters(&self) -> (FaultCounters, FaultCounters) {
        (self.outgoing.counters(), self.incoming.counters())
    }

    /// The wrapped transport.
    pub fn inner_mut(&mut self) -> &mut T {
        &mut self.inner
    }
}

impl<T: Transport> Transport for FaultyTransport<T> {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, LinkError> {
        let n = self.inner.read(buf)?;
        if self.stalled {
            self.incoming.count_stalled(n);
            return Ok(0);
        }
        self.incoming.corrupt(&mut buf[..n]);
        Ok(n)
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        if self.stalled {
            self.outgoing.count_stalled(bytes.len());
            return Ok(());
        }
        if self.outgoing.drop_write(bytes.len()) {
            return Ok(());
        }
        let mut copy = bytes.to_vec();
        self.outgoing.corrupt(&mut copy);
        self.inner.write_all(&copy)
    }

    fn name(&self) -> String {
        self.inner.name()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corruption_rate_is_close_to_configured() {
        let mut inj = FaultInjector::new(
            FaultConfig {
                corrupt_byte_rate: 0.01,
                drop_write_rate: 0.0,
            },
            42,
        );
        let mut buf = vec![0u8; 100_000];
        inj.corrupt(&mut buf);
        let changed = buf.iter().filter(|b| **b != 0).count() as f64;
        // Binomial(100000, 0.01): mean 1000, standard deviation 31.
        assert!((changed - 1000.0).abs() < 150.0, "{changed}");
        assert_eq!(inj.counters().bytes_corrupted as f64, changed);
    }

    #[test]
    fn gaussian_has_unit_variance() {
        let mut r = SplitMix64::new(7);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| r.next_gaussian()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var - 1.0).abs() < 0.05, "{var}");
    }
}
