//! XBee API frames: checksum, the escaping of API mode 2, typed frames, a pure encoder and a
//! streaming decoder.

mod checksum;
mod decoder;
mod encoder;
mod frame;
mod mode;

pub use checksum::{checksum, verify_checksum};
pub use decoder::{Decoder, DecoderStats, DEFAULT_MAX_FRAME_DATA_LEN};
pub use encoder::{encode_frame, encode_frame_data_into, encode_frame_into, MAX_LENGTH_FIELD};
pub use frame::{
    delivery_status_text, frame_type, tx_status_text, AtCommand, AtResponse, Frame, ReceivePacket,
    Rx16Packet, Rx64Packet, TransmitRequest, TransmitStatus, Tx16Request, Tx64Request, TxStatus,
    BROADCAST_64, COORDINATOR_64, UNKNOWN_16,
};
pub use mode::{needs_escape, ApiMode, ESCAPE, START_DELIMITER, XOFF, XON};
