//! Values from one thread to another in batches over a bounded channel: one channel operation
//! per batch instead of per value, and at most a few batches in flight, so that a producer
//! running ahead of its consumer (the fault-free twin of `run --inject`, the host's prediction
//! of `pil --check`) needs constant memory for any run length.
//!
//! ```
//! let (mut to, from) = twinrotor_sim::batch::channel::<u32>();
//! let producer = std::thread::spawn(move || {
//!     for k in 0..10_000 {
//!         to.push(k)?;
//!     }
//!     to.finish()
//! });
//! assert_eq!(from.sum::<u32>(), (0..10_000u32).sum::<u32>());
//! assert!(producer.join().unwrap().is_ok());
//! ```

use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

/// Values handed over at a time.
pub const BATCH: usize = 4096;

/// Batches in flight at most.
pub const BATCHES_IN_FLIGHT: usize = 4;

/// The receiving end was dropped (the consumer stopped): the producer should stop too.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Closed;

/// A sender and its receiver.
pub fn channel<T>() -> (BatchSender<T>, BatchReceiver<T>) {
    let (to, from) = sync_channel(BATCHES_IN_FLIGHT);
    (
        BatchSender {
            to,
            batch: Vec::with_capacity(BATCH),
        },
        BatchReceiver {
            from,
            batch: Vec::new().into_iter(),
        },
    )
}

/// The producer's end: values are sent a [`BATCH`] at a time.
#[derive(Debug)]
pub struct BatchSender<T> {
    to: SyncSender<Vec<T>>,
    batch: Vec<T>,
}

impl<T> BatchSender<T> {
    /// Queue `value`; a full batch is sent (blocking while [`BATCHES_IN_FLIGHT`] are waiting).
    pub fn push(&mut self, value: T) -> Result<(), Closed> {
        self.batch.push(value);
        if self.batch.len() == BATCH {
            self.send()?;
        }
        Ok(())
    }

    /// Send what is left; the receiver then ends after the last value.
    pub fn finish(mut self) -> Result<(), Closed> {
        self.send()
    }

    fn send(&mut self) -> Result<(), Closed> {
        let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
        self.to.send(batch).map_err(|_| Closed)
    }
}

/// The consumer's end: the values in order; `None` once the sender is gone and every value
/// was taken.
#[derive(Debug)]
pub struct BatchReceiver<T> {
    from: Receiver<Vec<T>>,
    batch: std::vec::IntoIter<T>,
}

impl<T> Iterator for BatchReceiver<T> {
    type Item = T;

    fn next(&mut self) -> Option<T> {
        loop {
            if let Some(value) = self.batch.next() {
                return Some(value);
            }
            self.batch = self.from.recv().ok()?.into_iter();
        }
    }
}
