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
//! Frame sizes on the wire (payload + 2 CRC + 1 COBS code + 1 delimiter, for payloads under
//! 254 bytes), min–max; "typical" is seq 60 000, t = 60 s, counts ±4096:
//!
//! | message       | bytes  | typical |
//! |---------------|--------|---------|
//! | `Hello`       | 8–14   | 9       |
//! | `Measurement` | 25–46  | 32      |
//! | `Command`     | 23–27  | 25      |
//! | `Stop`        | 6      | 6       |
//! | `Arm`         | 9–19   | 14      |
//! | `Disarm`      | 5      | 5       |
//! | `Status`      | 8–10   | 8       |
//!
//! Session: the firmware sends `Hello` (repeated until the host's first byte); the host sends
//! `Measurement`s, each answered with a `Command` carrying the same `seq` (zero while the
//! firmware is not armed) and the angles the firmware measured; `Arm` and `Disarm` are answered with `Status`; either side ends
//! with `Stop`.
//!
//! # What the CRC guarantees
//!
//! CRC-16/IBM-3740 detects every 1–3 bit error within a decoded frame. On the wire, a
//! single flipped bit in a COBS *data* byte is a single-bit error of the decoded frame, so that
//! frame is always rejected; if the flip makes the byte 0x00, the frame splits and the part
//! before the flip is always rejected as [`LinkError::Truncated`] (it ends inside a COBS group).
//! A code byte that becomes 0x00 leaves a strict prefix of the frame, which is always rejected
//! too (postcard needs every byte of the payload). Any other flip of a COBS *code* byte moves
//! where the decoder re-inserts zeros: a multi-byte error that the CRC (plus COBS and postcard
//! structure) catches with probability ≈ 1 − 2⁻¹⁶, not with certainty; the same holds for the
//! part after a split and for a corrupted delimiter (two frames merged). The tests check the
//! guaranteed cases for every bit of random frames and measure the rest (0 accepted out of
//! 7.6 million such flips in 200 000 frames).
//!
//! A frame whose delimiter is lost merges with the next frame, which is then lost too: a sender
//! should emit one [`DELIMITER`] before its first frame after a (re)connect; empty frames are
//! ignored.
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
    ArmState, ControllerId, Faults, MAX_PAYLOAD_LEN, Message, PROTOCOL_VERSION, StatusReason,
    StopReason,
};
pub use sequence::SequenceCheck;
