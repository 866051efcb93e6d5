//! Wire protocol between the firmware and the host plant (processor/hardware in the loop).
//!
//! `no_std`, no allocation. One [`Message`] per frame on a byte stream (UART, TCP):
//!
//! ```text
//! frame   = COBS(payload ++ crc) ++ 0x00
//! payload = postcard(Message)            variant index (varint), then the fields in order
//! crc     = CRC-16/IBM-3740(payload)     2 bytes, little-endian
//! ```
//!
//! postcard: integers other than `u8` are varints (signed ones zigzag-mapped), `f32` is 4 bytes
//! little-endian (bit pattern kept, NaN payloads included). Frames are at most
//! [`MAX_FRAME_LEN`] bytes on the wire.
//!
//! - [`encode`] writes one frame into a buffer.
//! - [`Decoder`] takes bytes one at a time or as a slice, and yields one
//!   `Result<Message, LinkError>` per frame; it resynchronises at each delimiter.
//! - [`SequenceCheck`] finds gaps in `seq`.
//!
//! Session: the firmware sends `Hello` (repeated until the host's first byte); the host sends
//! `Measurement`s, each answered with a `Command` carrying the same `seq` (zero while the
//! firmware is not armed) and the angles the firmware measured; `Arm` and `Disarm` are answered
//! with `Status`; `ParamList` and `ParamSet` (version 5) with `ParamInfo`, `ParamAck` or
//! `ParamRefused`; either side ends with `Stop`. A sender emits one [`DELIMITER`] before its
//! first frame after a (re)connect (a frame whose delimiter is lost merges with the next).
//! Frame sizes per message and what the CRC guarantees against bit errors on the wire:
//! `docs/architecture.md` §The link protocol.
//!
//! ```
//! use twinrotor_link::{ControllerId, FrameDecoder, MAX_FRAME_LEN, Message, encode};
//!
//! let hello = Message::Hello {
//!     protocol_version: 3,
//!     controller: ControllerId::Lqr,
//!     period_us: 1_000,
//! };
//! let mut buf = [0u8; MAX_FRAME_LEN];
//! let frame = encode(&hello, &mut buf)?;
//! assert_eq!(frame.len(), 9);
//! let mut decoder = FrameDecoder::new();
//! assert_eq!(decoder.push_slice(frame).next(), Some(Ok(hello)));
//! # Ok::<(), twinrotor_link::LinkError>(())
//! ```
#![no_std]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

// clap's `ValueEnum` derive (the `clap` feature, for the host's command line) names `::std`.
#[cfg(feature = "clap")]
extern crate std;

mod decoder;
mod error;
mod frame;
mod message;
mod sequence;

#[cfg(test)]
mod tests;

pub use decoder::{Decoder, FrameDecoder, Frames};
pub use error::LinkError;
pub use frame::{CRC_LEN, DELIMITER, MAX_DECODED_LEN, MAX_FRAME_LEN, encode};
pub use message::{
    ArmState, ControllerId, Faults, MAX_PAYLOAD_LEN, Message, PARAM_NAME_LEN, PARAM_UNIT_LEN,
    PROTOCOL_VERSION, ParamRefusal, StatusReason, StopReason,
};
pub use sequence::SequenceCheck;
