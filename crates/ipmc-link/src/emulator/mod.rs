//! The vehicle end of the link, emulated: the firmware's protocol handling, watchdog and 8-bit
//! PWM output, and the radio pair in between. `ipmc emulate` puts these on a serial port or a
//! pseudo-terminal; the library's tests put them on a fake transport.

mod firmware;
mod pwm;
mod radio;

pub use firmware::{Firmware, FirmwareConfig};
pub use pwm::Pwm8;
pub use radio::{BridgeOutput, RadioBridge, RadioIdentity};
