//! Streaming frame decoder: bytes in, messages (or the reason a frame was dropped) out.

use cobs::{DecodeResult, DecoderState};
use heapless::Vec;

use crate::{LinkError, MAX_DECODED_LEN, Message, frame::parse_decoded};

/// A decoder that accepts every message of this protocol.
///
/// ```
/// use twinrotor_link::{FrameDecoder, MAX_FRAME_LEN, Message, encode};
///
/// let mut buf = [0u8; MAX_FRAME_LEN];
/// let frame = encode(&Message::Disarm, &mut buf)?;
/// let mut decoder = FrameDecoder::new();
/// let (last, rest) = frame.split_last().unwrap();
/// assert!(rest.iter().all(|&b| decoder.push(b).is_none()));
/// assert_eq!(decoder.push(*last), Some(Ok(Message::Disarm)));
/// # Ok::<(), twinrotor_link::LinkError>(())
/// ```
pub type FrameDecoder = Decoder<MAX_DECODED_LEN>;

/// Streaming decoder for a byte stream of frames.
///
/// `N` is the capacity for one COBS-decoded frame (payload + CRC); [`FrameDecoder`] uses
/// [`MAX_DECODED_LEN`], the smallest that accepts every message. Each byte costs a constant
/// amount of work except a delimiter, which checks and parses the frame (O(N)).
///
/// Every frame ends in exactly one result: the message, or the error that dropped it.
/// Empty frames (two delimiters in a row) produce nothing, so a sender may emit a delimiter
/// first to flush a partial frame at the receiver. Whatever happens, decoding resumes with
/// the frame after the next delimiter.
///
/// ```
/// use twinrotor_link::{FrameDecoder, LinkError, MAX_FRAME_LEN, Message, encode};
///
/// let mut buf = [0u8; MAX_FRAME_LEN];
/// let mut stream = encode(&Message::Disarm, &mut buf)?.to_vec();
/// stream[1] ^= 0x04; // a bit flipped in transit
/// stream.extend_from_slice(encode(&Message::Disarm, &mut buf)?);
/// let results: Vec<_> = FrameDecoder::new().push_slice(&stream).collect();
/// assert_eq!(results, [Err(LinkError::BadCrc), Ok(Message::Disarm)]);
/// # Ok::<(), LinkError>(())
/// ```
#[derive(Debug)]
pub struct Decoder<const N: usize> {
    cobs: DecoderState,
    decoded: Vec<u8, N>,
    /// An oversized frame was reported; drop bytes up to the next delimiter.
    discarding: bool,
}

impl<const N: usize> Default for Decoder<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Decoder<N> {
    /// An empty decoder, waiting for the start of a frame.
    pub const fn new() -> Self {
        Self {
            cobs: DecoderState::Idle,
            decoded: Vec::new(),
            discarding: false,
        }
    }

    /// Drop any partial frame; the next byte starts a new frame.
    ///
    /// Only right after a link (re)connect: on a running stream a partial frame resynchronises
    /// at the next delimiter by itself.
    pub fn reset(&mut self) {
        *self = Self::new();
    }

    /// Push one byte. Returns `Some` when it ended a frame (a delimiter) or when the frame
    /// overflowed the buffer ([`LinkError::Oversized`], reported once; the decoder then
    /// discards up to the next delimiter).
    pub fn push(&mut self, byte: u8) -> Option<Result<Message, LinkError>> {
        if self.discarding {
            self.discarding = byte != crate::DELIMITER;
            return None;
        }
        match self.cobs.feed(byte) {
            Ok(DecodeResult::NoData) => None,
            Ok(DecodeResult::DataContinue(b)) => match self.decoded.push(b) {
                Ok(()) => None,
                Err(_) => {
                    self.reset();
                    self.discarding = true;
                    Some(Err(LinkError::Oversized))
                }
            },
            Ok(DecodeResult::DataComplete) => {
                let result = parse_decoded(&self.decoded);
                self.decoded.clear();
                Some(result)
            }
            // Only a delimiter in the middle of a COBS group fails; the state is Idle again.
            Err(_) => {
                self.decoded.clear();
                Some(Err(LinkError::Truncated))
            }
        }
    }

    /// Push a slice of bytes; the iterator yields one result per frame (as [`Decoder::push`])
    /// and consumes the bytes lazily: bytes not reached when it is dropped are not pushed
    /// (see [`Frames::remainder`]).
    pub fn push_slice<'d, 'b>(&'d mut self, bytes: &'b [u8]) -> Frames<'d, 'b, N> {
        Frames {
            decoder: self,
            bytes: bytes.iter(),
        }
    }
}

/// Iterator over the frame results of a slice, from [`Decoder::push_slice`].
///
/// ```
/// use twinrotor_link::{FrameDecoder, MAX_FRAME_LEN, Message, encode};
///
/// let mut buf = [0u8; MAX_FRAME_LEN];
/// let frame = encode(&Message::Disarm, &mut buf)?;
/// let stream = [frame, frame].concat();
/// let mut decoder = FrameDecoder::new();
/// let mut frames = decoder.push_slice(&stream);
/// assert_eq!(frames.next(), Some(Ok(Message::Disarm)));
/// assert_eq!(frames.remainder(), frame); // the second frame is not pushed yet
/// # Ok::<(), twinrotor_link::LinkError>(())
/// ```
#[derive(Debug)]
pub struct Frames<'d, 'b, const N: usize> {
    decoder: &'d mut Decoder<N>,
    bytes: core::slice::Iter<'b, u8>,
}

impl<'b, const N: usize> Frames<'_, 'b, N> {
    /// The bytes not pushed yet.
    pub fn remainder(&self) -> &'b [u8] {
        self.bytes.as_slice()
    }
}

impl<const N: usize> Iterator for Frames<'_, '_, N> {
    type Item = Result<Message, LinkError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.bytes
            .by_ref()
            .find_map(|&byte| self.decoder.push(byte))
    }
}
