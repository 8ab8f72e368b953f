//! The ipmc vehicle protocol: versioned messages between the PC and the vehicle's
//! microcontroller, carried as the RF payload of XBee frames or, in transparent mode, in the
//! framing of [`crate::transparent`].

mod fixed;
mod message;

pub use fixed::{
    FixedHertz, FixedVolts, Waveform, FULL_SCALE_RAW, FULL_SCALE_V, MAX_FREQUENCY_HZ,
    MAX_FREQUENCY_RAW, VOLT_LSB_V,
};
pub use message::{
    message_type, FaultCode, Message, SetDrive, Telemetry, VehicleState, PROTOCOL_VERSION,
};
