//! End-to-end tests of `ipmc drive` against `ipmc emulate` over a pseudo-terminal pair: the
//! emulated vehicle moves as eq 6.2 says for the commanded amplitude, and every injected fault
//! ends in a safe stop with the right reason, a complete CSV log and a finalized MCAP file.
//!
//! The emulator runs the seed's linear surrogate physics (`--physics surrogate`), which is
//! deterministic and far faster than real time, so the tests do not depend on the machine's
//! load. Each test takes a few seconds of wall time.

mod harness;

mod faults;
mod operator;
mod setup;
mod speed;
