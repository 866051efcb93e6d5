//! Frames over a byte stream with a deadline on every read: the host end of the link.

use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use twinrotor_link::{FrameDecoder, MAX_FRAME_LEN, Message, encode};

use super::error::PilError;

/// A byte stream whose reads can be bounded in time: TCP (QEMU) or a serial port (HIL).
pub trait Port: Read + Write {
    /// Make the next reads return (with `TimedOut`/`WouldBlock`) after `timeout` (> 0).
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()>;
}

impl Port for TcpStream {
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        TcpStream::set_read_timeout(self, Some(timeout))
    }
}

impl Port for Box<dyn serialport::SerialPort> {
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        self.set_timeout(timeout).map_err(std::io::Error::from)
    }
}

/// The peer went away (QEMU exited, cable pulled): reported as [`PilError::Closed`].
fn is_hang_up(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        ErrorKind::ConnectionReset
            | ErrorKind::ConnectionAborted
            | ErrorKind::BrokenPipe
            | ErrorKind::UnexpectedEof
    )
}

/// Sends messages and receives them, one frame at a time, never waiting past a deadline.
pub struct FrameLink<P> {
    port: P,
    decoder: FrameDecoder,
    buf: [u8; 256],
    start: usize,
    end: usize,
    /// The read timeout the port has now.
    read_timeout: Option<Duration>,
}

impl<P: Port> FrameLink<P> {
    /// Frames over `port`.
    pub fn new(port: P) -> Self {
        Self {
            port,
            decoder: FrameDecoder::new(),
            buf: [0; 256],
            start: 0,
            end: 0,
            read_timeout: None,
        }
    }

    /// Send `msg` as one frame; `during` names the step in errors.
    pub fn send(&mut self, msg: &Message, during: &str) -> Result<(), PilError> {
        let mut frame = [0u8; MAX_FRAME_LEN];
        let bytes = encode(msg, &mut frame)
            .map_err(|e| PilError::Protocol(format!("cannot encode {msg:?}: {e}")))?;
        self.send_raw(bytes, during)
    }

    /// Send bytes as they are (e.g. a lone delimiter that flushes the peer's decoder).
    pub fn send_raw(&mut self, bytes: &[u8], during: &str) -> Result<(), PilError> {
        self.port
            .write_all(bytes)
            .and_then(|()| self.port.flush())
            .map_err(|e| {
                if is_hang_up(&e) {
                    PilError::Closed {
                        during: during.to_string(),
                    }
                } else {
                    PilError::io(format!("writing to the link {during}"), e)
                }
            })
    }

    /// The next message, waiting at most `timeout`; `during` names the wait in errors. A frame
    /// the decoder rejects is an error (the lockstep cannot continue without it).
    pub fn recv(&mut self, timeout: Duration, during: &str) -> Result<Message, PilError> {
        let deadline = Instant::now() + timeout;
        // A frame's wait starts with the full timeout (one syscall per frame when it is new).
        if self.read_timeout != Some(timeout) {
            self.read_timeout = None;
        }
        loop {
            while self.start < self.end {
                let byte = self.buf[self.start];
                self.start += 1;
                match self.decoder.push(byte) {
                    Some(Ok(msg)) => return Ok(msg),
                    Some(Err(error)) => {
                        return Err(PilError::Frame {
                            error,
                            during: during.to_string(),
                        });
                    }
                    None => {}
                }
            }
            let remaining = deadline.saturating_duration_since(Instant::now());
            if remaining.is_zero() {
                return Err(PilError::Timeout {
                    what: during.trim_start_matches("while ").to_string(),
                    after: timeout,
                });
            }
            // One `setsockopt`/`tcsetattr` per frame, not per read (QEMU sends each byte on its
            // own): the timeout is set again only once less than half of it remains, so a read
            // ends at most half a timeout after the deadline.
            if self.read_timeout.is_none_or(|t| remaining < t / 2) {
                let timeout = remaining.max(Duration::from_millis(1));
                self.port
                    .set_read_timeout(timeout)
                    .map_err(|e| PilError::io("setting the link timeout", e))?;
                self.read_timeout = Some(timeout);
            }
            match self.port.read(&mut self.buf) {
                Ok(0) => {
                    return Err(PilError::Closed {
                        during: during.to_string(),
                    });
                }
                Ok(n) => {
                    self.start = 0;
                    self.end = n;
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                    ) => {}
                Err(e) if is_hang_up(&e) => {
                    return Err(PilError::Closed {
                        during: during.to_string(),
                    });
                }
                Err(e) => return Err(PilError::io(format!("reading from the link {during}"), e)),
            }
        }
    }

    /// Read and drop everything until the peer closes the stream, at most `timeout`; `true`
    /// if it closed.
    pub fn drain_until_closed(&mut self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            let remaining = deadline.saturating_duration_since(Instant::now());
            self.read_timeout = Some(remaining);
            if remaining.is_zero() || self.port.set_read_timeout(remaining).is_err() {
                return false;
            }
            match self.port.read(&mut self.buf) {
                Ok(0) => return true,
                Ok(_) => {}
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                    ) => {}
                Err(_) => return true,
            }
        }
    }

    /// The port.
    pub fn port_mut(&mut self) -> &mut P {
        &mut self.port
    }
}

/// A serial port read with `poll(2)` and `read(2)` directly, for a host that takes Ctrl-C from a
/// signalfd (`board`): serialport's own reads wait in `ppoll` with an empty signal mask, which
/// unblocks SIGINT during the wait, so Ctrl-C would end the process with the board armed.
pub struct SignalSafeTty {
    port: serialport::TTYPort,
    timeout: Duration,
}

impl SignalSafeTty {
    /// `port` (opened and configured by serialport), reads bounded by 100 ms until set.
    pub fn new(port: serialport::TTYPort) -> Self {
        Self {
            port,
            timeout: Duration::from_millis(100),
        }
    }
}

impl Read for SignalSafeTty {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        use std::os::fd::AsRawFd;
        let fd = self.port.as_raw_fd();
        let mut fds = [nix::poll::PollFd::new(fd, nix::poll::PollFlags::POLLIN)];
        let ms = i32::try_from(self.timeout.as_millis().max(1)).unwrap_or(i32::MAX);
        match nix::poll::poll(&mut fds, ms) {
            Ok(0) => Err(ErrorKind::TimedOut.into()),
            Ok(_) => nix::unistd::read(fd, buf).map_err(std::io::Error::from),
            Err(nix::errno::Errno::EINTR) => Err(ErrorKind::Interrupted.into()),
            Err(e) => Err(e.into()),
        }
    }
}

impl Write for SignalSafeTty {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        use std::os::fd::AsRawFd;
        nix::unistd::write(self.port.as_raw_fd(), buf).map_err(std::io::Error::from)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.port.flush()
    }
}

impl Port for SignalSafeTty {
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        self.timeout = timeout;
        Ok(())
    }
}
