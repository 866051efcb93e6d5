//! Everything that can go wrong on the link, one variant per cause.

/// Why a frame was not encoded or not accepted.
///
/// ```
/// use twinrotor_link::{FrameDecoder, LinkError};
///
/// // A lone byte and a delimiter: too short to hold a tag and the CRC.
/// let result = FrameDecoder::new().push_slice(&[0x02, 0x07, 0x00]).next();
/// assert_eq!(result, Some(Err(LinkError::Truncated)));
/// let gap = LinkError::SequenceGap { expected: 5, received: 9 };
/// assert_eq!(gap.to_string(), "sequence gap: expected 5, received 9");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum LinkError {
    /// [`crate::encode`]: the output buffer is shorter than the frame
    /// ([`crate::MAX_FRAME_LEN`] always suffices).
    BufferTooSmall,
    /// The frame decodes to more bytes than the decoder holds; the rest of it, up to the next
    /// delimiter, is discarded.
    Oversized,
    /// The frame ended before its COBS structure said it would, or it is too short to hold a
    /// message tag and the CRC: the tail of the frame was lost (or a COBS code byte is corrupt).
    Truncated,
    /// The CRC does not match the frame's contents: bytes were corrupted in transit.
    BadCrc,
    /// The CRC is right but the message variant index is not one of this protocol version's.
    UnknownMessage {
        /// The variant index received.
        tag: u32,
    },
    /// The CRC and the variant index are right but the fields do not decode exactly (an
    /// unknown enum value inside, a bad varint, missing or trailing bytes): a peer with a
    /// different protocol version.
    Malformed,
    /// [`crate::SequenceCheck`]: a sequence number is not the successor of the previous one.
    SequenceGap {
        /// The successor of the previous sequence number.
        expected: u32,
        /// The sequence number that came instead.
        received: u32,
    },
}

impl core::fmt::Display for LinkError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::BufferTooSmall => f.write_str("output buffer too small for the frame"),
            Self::Oversized => f.write_str("frame longer than the decoder buffer"),
            Self::Truncated => f.write_str("truncated frame"),
            Self::BadCrc => f.write_str("CRC mismatch"),
            Self::UnknownMessage { tag } => write!(f, "unknown message type {tag}"),
            Self::Malformed => f.write_str("message fields do not decode"),
            Self::SequenceGap { expected, received } => {
                write!(f, "sequence gap: expected {expected}, received {received}")
            }
        }
    }
}

impl core::error::Error for LinkError {}
