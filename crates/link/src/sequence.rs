//! Sequence-number continuity, kept out of the decoder: which messages carry a sequence and
//! which direction they go is the caller's business.

use crate::LinkError;

/// Checks that sequence numbers follow each other (+1, wrapping at `u32::MAX`).
///
/// The first number is accepted as it comes. After a gap the check resynchronises on the
/// number received, so one burst of lost frames is reported once.
///
/// ```
/// use twinrotor_link::{LinkError, SequenceCheck};
///
/// let mut check = SequenceCheck::new();
/// assert_eq!(check.check(u32::MAX), Ok(()));
/// assert_eq!(check.check(0), Ok(())); // wraps
/// assert_eq!(check.check(3), Err(LinkError::SequenceGap { expected: 1, received: 3 }));
/// assert_eq!(check.check(4), Ok(())); // resynchronised on 3
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SequenceCheck {
    expected: Option<u32>,
}

impl SequenceCheck {
    /// A check that accepts any first number.
    pub const fn new() -> Self {
        Self { expected: None }
    }

    /// Accept `seq` if it is the successor of the previous one.
    ///
    /// # Errors
    /// [`LinkError::SequenceGap`] otherwise (lost, repeated or reordered frames).
    pub fn check(&mut self, seq: u32) -> Result<(), LinkError> {
        let expected = self.expected;
        self.expected = Some(seq.wrapping_add(1));
        match expected {
            Some(expected) if expected != seq => Err(LinkError::SequenceGap {
                expected,
                received: seq,
            }),
            _ => Ok(()),
        }
    }

    /// Whether `seq` is at or behind the last number seen (a repeated or reordered frame, not
    /// a later one): `false` before the first number. Wrapping: of two numbers, the one less
    /// than 2³¹ steps ahead of the other is the later.
    ///
    /// ```
    /// use twinrotor_link::SequenceCheck;
    ///
    /// let mut check = SequenceCheck::new();
    /// assert!(!check.is_behind(7));
    /// let _ = check.check(10);
    /// assert!(check.is_behind(10) && check.is_behind(0));
    /// assert!(!check.is_behind(11) && !check.is_behind(40));
    /// let _ = check.check(u32::MAX);
    /// assert!(!check.is_behind(0)); // wraps
    /// ```
    pub fn is_behind(&self, seq: u32) -> bool {
        self.expected
            .is_some_and(|next| next.wrapping_sub(seq.wrapping_add(1)) < 1 << 31)
    }

    /// The number the next [`SequenceCheck::check`] accepts, if one was seen.
    pub const fn expected(&self) -> Option<u32> {
        self.expected
    }

    /// Forget the previous number (new run).
    pub fn reset(&mut self) {
        self.expected = None;
    }
}
