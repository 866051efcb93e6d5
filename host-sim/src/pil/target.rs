//! A firmware on the other end of a link (QEMU over TCP, a board over a serial port) as a
//! lockstep [`Target`].

use std::time::Duration;

use twinrotor_link::{Message, StopReason};

use super::error::PilError;
use super::exchange::{Answer, Hello, Status, Target};
use super::link::{FrameLink, Port};

/// Bounds on every wait of a link session.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Timeouts {
    /// For `Hello` after the link opened.
    pub hello: Duration,
    /// For each `Command` after its `Measurement` was sent.
    pub frame: Duration,
    /// For the peer to close the link after `Stop`.
    pub close: Duration,
}

impl Timeouts {
    /// Generous defaults for QEMU: 10 s for `Hello`, 2 s per frame, 5 s to close.
    pub const PIL: Self = Self {
        hello: Duration::from_secs(10),
        frame: Duration::from_secs(2),
        close: Duration::from_secs(5),
    };
}

/// The host end of a link session with a firmware.
pub struct LinkTarget<P> {
    link: FrameLink<P>,
    timeouts: Timeouts,
    /// Whether the peer is expected to close the stream after `Stop` (QEMU exits; a board
    /// keeps its serial port open).
    closes_after_stop: bool,
    /// The firmware's Hello, once received.
    hello: Option<Message>,
    /// An answer other than Hello was received (no more Hello repeats can be queued).
    answered: bool,
}

impl<P: Port> LinkTarget<P> {
    /// A session over `port`.
    pub fn new(port: P, timeouts: Timeouts, closes_after_stop: bool) -> Self {
        Self {
            link: FrameLink::new(port),
            timeouts,
            closes_after_stop,
            hello: None,
            answered: false,
        }
    }

    /// The frame link.
    pub fn link_mut(&mut self) -> &mut FrameLink<P> {
        &mut self.link
    }

    /// The next message, within the frame timeout; `during` names the wait in errors.
    fn reply(&mut self, during: &str) -> Result<Message, PilError> {
        let mut reply = self.link.recv(self.timeouts.frame, during)?;
        // Repeats of the Hello sent before the firmware heard the host may still be queued
        // (a pseudo-terminal keeps them): skip them until the first other answer.
        while !self.answered && Some(reply) == self.hello {
            reply = self.link.recv(self.timeouts.frame, during)?;
        }
        self.answered = true;
        Ok(reply)
    }

    fn unexpected(msg: &Message, during: &str) -> PilError {
        match *msg {
            Message::Stop { reason } => PilError::StoppedByPeer {
                reason,
                during: during.to_string(),
            },
            other => PilError::Protocol(format!("unexpected {other:?} {during}")),
        }
    }
}

impl<P: Port> Target for LinkTarget<P> {
    fn start(&mut self) -> Result<Hello, PilError> {
        let during = "while waiting for the firmware's Hello";
        let deadline = std::time::Instant::now() + self.timeouts.hello;
        loop {
            // The firmware repeats its Hello until answered: the first one seen may be cut
            // (the port opened in the middle of it), so bad frames before a Hello are skipped.
            let remaining = deadline.saturating_duration_since(std::time::Instant::now());
            let frame = match self.link.recv(remaining, during) {
                Err(PilError::Frame { .. }) => continue,
                Err(PilError::Timeout { what, .. }) => {
                    return Err(PilError::Timeout {
                        what,
                        after: self.timeouts.hello,
                    });
                }
                other => other?,
            };
            return match frame {
                Message::Hello {
                    protocol_version,
                    controller,
                    period_us,
                } => {
                    // A lone delimiter ends any partial frame the firmware may hold.
                    self.link
                        .send_raw(&[twinrotor_link::DELIMITER], "after the firmware's Hello")?;
                    self.hello = Some(frame);
                    Ok(Hello {
                        protocol_version,
                        controller,
                        period_us,
                    })
                }
                other => Err(Self::unexpected(&other, during)),
            };
        }
    }

    fn request(&mut self, request: &Message) -> Result<Status, PilError> {
        let name = match request {
            Message::Arm { .. } => "Arm",
            _ => "Disarm",
        };
        self.link.send(request, &format!("while sending {name}"))?;
        let during = format!("while waiting for the firmware's Status after {name}");
        match self.reply(&during)? {
            Message::Status {
                state,
                reason,
                valid_readings,
            } => Ok(Status {
                state,
                reason,
                valid_readings,
            }),
            other => Err(Self::unexpected(&other, &during)),
        }
    }

    fn exchange(&mut self, measurement: &Message) -> Result<Answer, PilError> {
        let seq = measurement.seq().unwrap_or_default();
        self.link.send(
            measurement,
            &format!("while sending the measurement of period {seq}"),
        )?;
        let during = format!("while waiting for the command of period {seq}");
        match self.reply(&during)? {
            Message::Command {
                seq: answered,
                u,
                faults,
                angle,
            } if answered == seq => Ok(Answer { u, faults, angle }),
            Message::Command { seq: answered, .. } => Err(PilError::Protocol(format!(
                "the firmware answered period {answered} when period {seq} was asked"
            ))),
            other => Err(Self::unexpected(&other, &during)),
        }
    }

    fn param(&mut self, request: &Message) -> Result<Message, PilError> {
        self.link
            .send(request, "while sending a parameter request")?;
        let during = format!("while waiting for the answer to {request:?}");
        match self.reply(&during)? {
            answer @ (Message::ParamInfo { .. }
            | Message::ParamAck { .. }
            | Message::ParamRefused { .. }) => Ok(answer),
            other => Err(Self::unexpected(&other, &during)),
        }
    }

    fn finish(&mut self) -> Result<(), PilError> {
        let stop = Message::Stop {
            reason: StopReason::DONE,
        };
        self.link.send(&stop, "while sending Stop")?;
        if self.closes_after_stop && !self.link.drain_until_closed(self.timeouts.close) {
            return Err(PilError::Timeout {
                what: "the firmware to end after Stop".into(),
                after: self.timeouts.close,
            });
        }
        Ok(())
    }
}
