//! One frame: `COBS(postcard(message) ++ crc16_le(postcard(message))) ++ 0x00`.

use crate::{LinkError, MAX_PAYLOAD_LEN, Message, message::MESSAGE_KINDS};

/// The frame delimiter. COBS guarantees it appears nowhere else in a frame.
///
/// ```
/// use twinrotor_link::{DELIMITER, MAX_FRAME_LEN, Message, encode};
///
/// let mut buf = [0u8; MAX_FRAME_LEN];
/// let frame = encode(&Message::Disarm, &mut buf)?;
/// assert_eq!(frame.iter().position(|&b| b == DELIMITER), Some(frame.len() - 1));
/// # Ok::<(), twinrotor_link::LinkError>(())
/// ```
pub const DELIMITER: u8 = 0x00;

/// CRC-16/IBM-3740 (a.k.a. CRC-16/CCITT-FALSE): poly 0x1021, init 0xFFFF, not reflected,
/// no final xor; check value 0x29B1. Appended little-endian after the postcard payload.
///
/// The polynomial has Hamming distance 4 up to 32 751 bits and the factor `x + 1`, so within
/// one decoded frame (≤ [`MAX_DECODED_LEN`] bytes) it detects every error of 1–3 bits, every
/// odd number of bit errors and every burst of ≤ 16 bits.
const CRC: crc::Crc<u16> = crc::Crc::<u16>::new(&crc::CRC_16_IBM_3740);

/// Bytes of CRC at the end of a decoded frame.
///
/// ```
/// use twinrotor_link::{CRC_LEN, MAX_DECODED_LEN, MAX_PAYLOAD_LEN};
/// assert_eq!(MAX_DECODED_LEN, MAX_PAYLOAD_LEN + CRC_LEN);
/// ```
pub const CRC_LEN: usize = 2;

/// Longest decoded frame (postcard payload + CRC): the decoder capacity that accepts every
/// message, see [`crate::FrameDecoder`].
pub const MAX_DECODED_LEN: usize = MAX_PAYLOAD_LEN + CRC_LEN;

/// Longest frame on the wire, bytes, delimiter included: the buffer size for [`encode`].
///
/// ```
/// use twinrotor_link::{MAX_FRAME_LEN, Message, encode};
///
/// let longest = Message::Measurement {
///     seq: u32::MAX,
///     time_us: u64::MAX,
///     counts: [i32::MIN; 2],
///     reference: [0.0; 2],
///     reference_rate: [0.0; 2],
/// };
/// let mut buf = [0u8; MAX_FRAME_LEN];
/// assert_eq!(encode(&longest, &mut buf)?.len(), MAX_FRAME_LEN);
/// # Ok::<(), twinrotor_link::LinkError>(())
/// ```
pub const MAX_FRAME_LEN: usize = cobs::max_encoding_length(MAX_DECODED_LEN) + 1;

/// Encode `msg` as one frame into `out`; returns the frame, delimiter included.
///
/// # Errors
/// [`LinkError::BufferTooSmall`] if `out` is shorter than the frame; an `out` of
/// [`MAX_FRAME_LEN`] bytes always suffices.
///
/// ```
/// use twinrotor_link::{LinkError, Message, StopReason, encode};
///
/// let stop = Message::Stop { reason: StopReason::DONE };
/// let mut buf = [0u8; 6];
/// assert_eq!(encode(&stop, &mut buf)?.len(), 6);
/// assert_eq!(encode(&stop, &mut buf[..5]), Err(LinkError::BufferTooSmall));
/// # Ok::<(), LinkError>(())
/// ```
pub fn encode<'a>(msg: &Message, out: &'a mut [u8]) -> Result<&'a [u8], LinkError> {
    // MAX_DECODED_LEN fits every message, so these `BufferTooSmall`s cannot happen.
    let mut decoded = [0u8; MAX_DECODED_LEN];
    let payload_len = postcard::to_slice(msg, &mut decoded)
        .map_err(|_| LinkError::BufferTooSmall)?
        .len();
    let frame_len = payload_len + CRC_LEN;
    let (payload, tail) = decoded
        .split_at_mut_checked(payload_len)
        .ok_or(LinkError::BufferTooSmall)?;
    let crc = CRC.checksum(payload).to_le_bytes();
    tail.get_mut(..CRC_LEN)
        .ok_or(LinkError::BufferTooSmall)?
        .copy_from_slice(&crc);
    let decoded = decoded.get(..frame_len).ok_or(LinkError::BufferTooSmall)?;
    frame_decoded(decoded, out)
}

/// COBS-encode already decoded frame bytes into `out` and append the delimiter.
pub(crate) fn frame_decoded<'a>(decoded: &[u8], out: &'a mut [u8]) -> Result<&'a [u8], LinkError> {
    let body_len = cobs::try_encode(decoded, out).map_err(|_| LinkError::BufferTooSmall)?;
    *out.get_mut(body_len).ok_or(LinkError::BufferTooSmall)? = DELIMITER;
    out.get(..=body_len).ok_or(LinkError::BufferTooSmall)
}

/// Check and parse the bytes of one COBS-decoded frame (payload ++ CRC).
pub(crate) fn parse_decoded(decoded: &[u8]) -> Result<Message, LinkError> {
    let (payload, crc) = decoded
        .split_last_chunk::<CRC_LEN>()
        .filter(|(payload, _)| !payload.is_empty())
        .ok_or(LinkError::Truncated)?;
    if CRC.checksum(payload) != u16::from_le_bytes(*crc) {
        return Err(LinkError::BadCrc);
    }
    // The variant index is the payload's leading varint (postcard's enum encoding).
    let (tag, _) = postcard::take_from_bytes::<u32>(payload).map_err(|_| LinkError::Malformed)?;
    if tag >= MESSAGE_KINDS {
        return Err(LinkError::UnknownMessage { tag });
    }
    match postcard::take_from_bytes::<Message>(payload) {
        Ok((msg, [])) => Ok(msg),
        Ok(_) | Err(_) => Err(LinkError::Malformed),
    }
}

#[cfg(test)]
pub(crate) fn crc16(bytes: &[u8]) -> u16 {
    CRC.checksum(bytes)
}
