//! What `board` and `board check` share: Ctrl-C as a signalfd, and the board's serial port up
//! to its `Hello`.

use std::time::{Duration, Instant};

use nix::sys::signal::{SigSet, Signal};
use nix::sys::signalfd::{SfdFlags, SignalFd};

use crate::cli::CliError;
use crate::pil::link::SignalSafeTty;
use crate::pil::{Hello, LinkTarget, PilError, Target, Timeouts};

/// The board's `Hello` is awaited in slices of this length (Ctrl-C is checked between them).
const HELLO_SLICE: Duration = Duration::from_millis(200);

/// SIGINT and SIGTERM, blocked and read from a non-blocking signalfd: a run ends with Disarm
/// and Stop rather than with the board armed or pulsing. Block it before any thread starts
/// (the DILQRC design runs on a thread pool), so that no thread takes the default action.
pub struct CtrlC(SignalFd);

impl CtrlC {
    /// Block SIGINT and SIGTERM on this thread and read them from now on.
    pub fn block() -> Result<Self, CliError> {
        let mut mask = SigSet::empty();
        mask.add(Signal::SIGINT);
        mask.add(Signal::SIGTERM);
        mask.thread_block()
            .and_then(|()| SignalFd::with_flags(&mask, SfdFlags::SFD_NONBLOCK))
            .map(Self)
            .map_err(|e| format!("cannot catch Ctrl-C: {e}").into())
    }

    /// A signal arrived since the last call.
    pub fn pending(&mut self) -> bool {
        matches!(self.0.read_signal(), Ok(Some(_)))
    }
}

/// Open the board's port and wait for its `Hello` (at most `serial.hello_timeout_ms`, Ctrl-C
/// ends the wait); `frame` bounds every later answer. `who` names the command in messages.
pub fn connect(
    serial: &super::shared::SerialArgs,
    frame: Duration,
    quiet: bool,
    who: &str,
    signals: &mut CtrlC,
) -> Result<(LinkTarget<SignalSafeTty>, Hello), CliError> {
    let port = serial.port();
    let hello_timeout = Duration::from_millis(serial.hello_timeout_ms.max(1));
    let timeouts = Timeouts {
        // Waited for in slices, to notice Ctrl-C.
        hello: hello_timeout.min(HELLO_SLICE),
        frame,
        close: Duration::ZERO,
    };
    let tty = serialport::new(port, serial.baud)
        .timeout(Duration::from_millis(100))
        .open_native()
        .map_err(|e| format!("opening serial port {port} at {} Bd: {e}", serial.baud))?;
    let mut target = LinkTarget::new(SignalSafeTty::new(tty), timeouts, false);
    if !quiet {
        eprintln!("{who}: waiting for the board's Hello on {port}");
    }
    let waiting = Instant::now();
    loop {
        if signals.pending() {
            return Err("interrupted while waiting for the board's Hello".into());
        }
        match target.start() {
            Err(PilError::Timeout { .. }) if waiting.elapsed() < hello_timeout => {}
            Err(PilError::Timeout { .. }) => {
                return Err(CliError::from(format!(
                    "timed out after {:.1} s waiting for the board's Hello on {port}: the board \
                     did not answer (check the port, the baud rate and that the firmware was \
                     built for the rig: --features stm32f4,<controller>)",
                    hello_timeout.as_secs_f64()
                )));
            }
            other => return Ok((target, other?)),
        }
    }
}
