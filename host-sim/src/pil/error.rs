//! Everything that can end a PIL/HIL run early, each with a message that says what to do.

use std::fmt;
use std::time::Duration;

use twinrotor_link::{LinkError, StopReason};

use crate::controllers::ControllerError;
use crate::rig::RigChoiceError;
use crate::scenario::ScenarioError;
use crate::tick::SinkError;

/// Why a processor/hardware-in-the-loop run failed.
#[derive(Debug)]
pub enum PilError {
    /// The QEMU executable was not found.
    QemuMissing {
        /// The program that was looked for.
        program: String,
    },
    /// QEMU could not be started, or an operating-system call on the link failed.
    Io {
        /// What was being done.
        context: String,
        /// The error.
        error: std::io::Error,
    },
    /// The firmware (QEMU) ended before the run did.
    FirmwareExited {
        /// Exit status of QEMU, `None` if killed by a signal.
        code: Option<i32>,
        /// What the exit code means (the firmware's `Exit` codes).
        meaning: &'static str,
        /// Where in the run it happened.
        during: String,
        /// The last lines QEMU printed (semihosting output, QEMU's own errors).
        output: String,
    },
    /// A wait ran out.
    Timeout {
        /// What was awaited.
        what: String,
        /// How long.
        after: Duration,
    },
    /// The peer closed the link.
    Closed {
        /// Where in the run it happened.
        during: String,
    },
    /// A frame from the peer was rejected (bad CRC, truncated, unknown type, ...).
    Frame {
        /// The decoder's reason.
        error: LinkError,
        /// Where in the run it happened.
        during: String,
    },
    /// The peer sent a valid frame that breaks the session (wrong version, controller,
    /// period or sequence number, unexpected message).
    Protocol(String),
    /// The peer ended the run with `Stop`.
    StoppedByPeer {
        /// The reason it gave.
        reason: StopReason,
        /// Where in the run it happened.
        during: String,
    },
    /// Building the firmware failed.
    Build(String),
    /// Bad options (unknown controller or scenario, mismatched plant...).
    Config(String),
    /// The rig is of another plant than the controller's.
    Rig(RigChoiceError),
    /// The controller could not be built from the rig.
    Controller(ControllerError),
    /// The scenario is unknown or does not fit the run.
    Scenario(ScenarioError),
    /// A recorder of the run failed (writing the CSV, ...).
    Sink(SinkError),
    /// A board run failed after the board was armed; it was then sent `Disarm` and `Stop`.
    WhileArmed {
        /// What went wrong.
        error: Box<PilError>,
        /// `None` if `Disarm` and `Stop` went out and the board answered disarmed, else why
        /// not.
        shutdown: Option<Box<PilError>>,
    },
}

/// Text for the firmware's exit codes (`twinrotor_runtime::Exit::code`).
pub fn exit_meaning(code: Option<i32>) -> &'static str {
    match code {
        Some(0) => "normal end",
        Some(1) => "QEMU error or CPU lockup (check the ELF and the QEMU machine)",
        Some(2) => "the firmware was stopped by the host",
        Some(3) => "the firmware received a message it does not expect",
        Some(4) => "the firmware received too many bad frames in a row",
        Some(5) => {
            "the firmware's idle watchdog fired (no byte from the host for ~10 s, or the host closed its pipe)"
        }
        Some(6) => "the firmware rejected its controller configuration",
        Some(101) => "the firmware panicked",
        Some(_) => "unknown exit code",
        None => "killed by a signal",
    }
}

fn stop_meaning(reason: StopReason) -> &'static str {
    match reason {
        StopReason::DONE => "done",
        StopReason::FAULT => "fault",
        StopReason::TIMEOUT => "timeout",
        StopReason::PROTOCOL => "protocol error",
        StopReason::REQUESTED => "requested",
        _ => "unknown reason",
    }
}

impl fmt::Display for PilError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::QemuMissing { program } => write!(
                f,
                "QEMU not found ('{program}'): install it (Debian/Ubuntu: apt-get install \
                 qemu-system-arm) or pass --qemu PATH"
            ),
            Self::Io { context, error } => write!(f, "{context}: {error}"),
            Self::FirmwareExited {
                code,
                meaning,
                during,
                output,
            } => {
                let code = code.map_or_else(|| "none".to_string(), |c| c.to_string());
                write!(
                    f,
                    "the firmware exited {during} (exit code {code}: {meaning})"
                )?;
                if !output.trim().is_empty() {
                    write!(f, "; QEMU output: {}", output.trim().replace('\n', " | "))?;
                }
                Ok(())
            }
            Self::Timeout { what, after } => {
                write!(
                    f,
                    "timed out after {:.1} s waiting for {what}",
                    after.as_secs_f64()
                )
            }
            Self::Closed { during } => write!(f, "the link closed {during}"),
            Self::Frame { error, during } => {
                write!(f, "corrupt frame from the firmware {during}: {error}")
            }
            Self::Protocol(msg) => write!(f, "protocol error: {msg}"),
            Self::StoppedByPeer { reason, during } => write!(
                f,
                "the firmware stopped the run {during} (Stop: {}, code {})",
                stop_meaning(*reason),
                reason.code()
            ),
            Self::Build(msg) => write!(f, "building the firmware failed: {msg}"),
            Self::Config(msg) => f.write_str(msg),
            Self::Rig(e) => e.fmt(f),
            Self::Controller(e) => e.fmt(f),
            Self::Scenario(e) => e.fmt(f),
            Self::Sink(e) => e.fmt(f),
            Self::WhileArmed { error, shutdown } => match shutdown {
                None => write!(f, "{error}; the board was disarmed and stopped"),
                Some(e) => write!(
                    f,
                    "{error}; disarming the board failed too ({e}): cut the motor power"
                ),
            },
        }
    }
}

impl std::error::Error for PilError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { error, .. } => Some(error),
            Self::Frame { error, .. } => Some(error),
            Self::Rig(e) => e.source(),
            Self::Controller(e) => e.source(),
            Self::Scenario(e) => e.source(),
            Self::Sink(e) => e.source(),
            Self::WhileArmed { error, .. } => Some(error.as_ref()),
            _ => None,
        }
    }
}

impl From<RigChoiceError> for PilError {
    fn from(e: RigChoiceError) -> Self {
        Self::Rig(e)
    }
}

impl From<ControllerError> for PilError {
    fn from(e: ControllerError) -> Self {
        Self::Controller(e)
    }
}

impl From<ScenarioError> for PilError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(e)
    }
}

impl From<SinkError> for PilError {
    fn from(e: SinkError) -> Self {
        Self::Sink(e)
    }
}

impl PilError {
    /// An I/O error with what was being done.
    pub fn io(context: impl Into<String>, error: std::io::Error) -> Self {
        Self::Io {
            context: context.into(),
            error,
        }
    }
}
