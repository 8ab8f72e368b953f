//! # ipmc-link
//!
//! The radio link between a PC and an IPMC-propelled vehicle (seed ch 4.5.2: an XBee PRO on the
//! PC's serial port, another on the vehicle talking to an ATmega328 that turns commands into a
//! PWM approximation of the fin's sine voltage), and the safety logic of driving a real vehicle
//! over it. Layers, bottom up:
//!
//! - [`xbee`]: API frames for API mode 1 and 2 (escaping), checksum, length bounds, the frame
//!   types of 802.15.4 and Zigbee/DigiMesh radios and local AT commands; a pure encoder and a
//!   byte-fed streaming [`xbee::Decoder`] that resynchronises on garbage and counts drops.
//! - [`transparent`]: a COBS/CRC-16 framing for radios left in transparent mode.
//! - [`protocol`]: the versioned vehicle protocol ([`Message`]): SetDrive, Stop, Ping; Ack,
//!   Telemetry, Fault. Voltages are bounded to +/-5 V by the encoding itself.
//! - [`PayloadCodec`]: payloads to wire bytes and back for a [`LinkConfig`].
//! - [`transport`]: the [`Transport`] trait, the serial port, a fake pair and fault injection.
//! - [`safety`]: setpoint limits and the [`Supervisor`] state machine (stop on Ctrl-C, errors,
//!   pose silence, missing acks; reconnect with backoff keeping the vehicle stopped).
//! - [`Session`]: the above glued into one drive-loop turn, with no clock and no I/O of its own.
//! - [`emulator`]: the vehicle side (firmware with watchdog and 8-bit PWM, the radio pair) for
//!   `ipmc emulate` and for tests without hardware.
//!
//! The byte layouts are documented for firmware authors in `docs/protocol.md`.

mod codec;
pub mod emulator;
mod error;
pub mod protocol;
pub mod safety;
mod session;
pub mod transparent;
pub mod transport;
pub mod xbee;

pub use codec::{CodecStats, Inbound, LinkConfig, LinkMode, PayloadCodec, RadioFamily};
pub use error::{hex, LinkError};
pub use protocol::{FaultCode, Message, SetDrive, Telemetry, VehicleState, Waveform};
pub use safety::{
    Action, Clock, DriveLimits, ManualClock, MonotonicClock, Outcome, PhaseName, Setpoint,
    StopReason, Supervisor, SupervisorConfig, Warning,
};
pub use session::{LinkStats, Session, SessionEvent};
pub use transport::{Connector, Transport};
