//! The semihosting pipe transport of the QEMU board: two named pipes (FIFOs) in a private
//! temporary directory, one per direction, that the firmware reads and writes whole frames on
//! with `SYS_READ`/`SYS_WRITE` (QEMU `-semihosting-config ...,arg=pil-pipes,arg=IN,arg=OUT`).
//!
//! A lockstep round trip through the emulated UART costs ~2 ms (the UART model moves one byte
//! per pass of QEMU's main loop); through the pipes it is one write and one read per frame on
//! each side.
//!
//! Opening order (each `open` of a FIFO blocks until the other end is open too): the firmware
//! opens `IN` for reading, then `OUT` for writing; the host opens `IN` for writing (retried
//! without blocking, so that a QEMU that died is noticed), then `OUT` for reading (at once,
//! without blocking). Reads wait in `poll` with the link's timeout; the firmware's exit closes
//! `OUT`, which the host reads as end of file.

use std::fs::{File, OpenOptions};
use std::io::{ErrorKind, Read, Write};
use std::os::fd::AsRawFd;
use std::os::unix::fs::OpenOptionsExt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use nix::fcntl::{FcntlArg, OFlag, fcntl};
use nix::poll::{PollFd, PollFlags, poll};
use nix::sys::stat::Mode;

use super::error::PilError;
use super::link::Port;

/// The two FIFOs of one run; the directory is removed when dropped.
pub struct PipePaths {
    dir: PathBuf,
    /// Host → firmware.
    pub to_firmware: PathBuf,
    /// Firmware → host.
    pub from_firmware: PathBuf,
}

impl PipePaths {
    /// Make both FIFOs in a new directory under the system's temporary directory.
    pub fn create() -> Result<Self, PilError> {
        static RUN: AtomicU32 = AtomicU32::new(0);
        let dir = std::env::temp_dir().join(format!(
            "twinrotor-pil-{}-{}",
            std::process::id(),
            RUN.fetch_add(1, Ordering::Relaxed)
        ));
        // QEMU's option syntax splits at commas, the firmware's command line at spaces.
        let text = dir.to_string_lossy();
        if text.contains([',', ' ']) || text.len() > 200 {
            return Err(PilError::Config(format!(
                "the temporary directory {text} has a comma or space in its path, or is too \
                 long, for QEMU's semihosting arguments: set TMPDIR to another directory"
            )));
        }
        std::fs::create_dir(&dir)
            .map_err(|e| PilError::io(format!("creating {}", dir.display()), e))?;
        let paths = Self {
            to_firmware: dir.join("in"),
            from_firmware: dir.join("out"),
            dir,
        };
        for path in [&paths.to_firmware, &paths.from_firmware] {
            nix::unistd::mkfifo(path, Mode::S_IRUSR | Mode::S_IWUSR).map_err(|e| {
                PilError::io(format!("creating the pipe {}", path.display()), e.into())
            })?;
        }
        Ok(paths)
    }

    /// The semihosting arguments that name both pipes to the firmware.
    pub fn semihosting_args(&self) -> String {
        format!(
            "arg=pil-pipes,arg={},arg={}",
            self.to_firmware.display(),
            self.from_firmware.display()
        )
    }
}

impl Drop for PipePaths {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The host's ends of both pipes as one byte stream.
pub struct PipePort {
    to_firmware: File,
    from_firmware: File,
    read_timeout: Duration,
}

impl PipePort {
    /// Open both pipes in the firmware's order. `alive` is asked between attempts and ends the
    /// wait with its error (QEMU exited); `timeout` bounds the whole wait.
    pub fn open(
        paths: &PipePaths,
        timeout: Duration,
        mut alive: impl FnMut() -> Result<(), PilError>,
    ) -> Result<Self, PilError> {
        let deadline = Instant::now() + timeout;
        let to_firmware = loop {
            // Without O_NONBLOCK this open would wait for ever for a firmware that never
            // opens its end; with it, it fails (ENXIO) until the firmware has.
            match OpenOptions::new()
                .write(true)
                .custom_flags(nix::libc::O_NONBLOCK)
                .open(&paths.to_firmware)
            {
                Ok(file) => break file,
                Err(e) if e.raw_os_error() == Some(nix::libc::ENXIO) => {}
                Err(e) => return Err(PilError::io("opening the pipe to the firmware", e)),
            }
            alive()?;
            if Instant::now() >= deadline {
                return Err(PilError::Timeout {
                    what: "the firmware to open its semihosting pipes".into(),
                    after: timeout,
                });
            }
            std::thread::sleep(Duration::from_millis(2));
        };
        // Writes block again (a frame always fits the pipe's buffer in lockstep).
        fcntl(to_firmware.as_raw_fd(), FcntlArg::F_SETFL(OFlag::empty()))
            .map_err(|e| PilError::io("configuring the pipe to the firmware", e.into()))?;
        let from_firmware = OpenOptions::new()
            .read(true)
            .custom_flags(nix::libc::O_NONBLOCK)
            .open(&paths.from_firmware)
            .map_err(|e| PilError::io("opening the pipe from the firmware", e))?;
        Ok(Self {
            to_firmware,
            from_firmware,
            read_timeout: Duration::from_secs(1),
        })
    }
}

impl Read for PipePort {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let millis = i32::try_from(self.read_timeout.as_millis().max(1)).unwrap_or(i32::MAX);
        let mut fds = [PollFd::new(
            self.from_firmware.as_raw_fd(),
            PollFlags::POLLIN,
        )];
        match poll(&mut fds, millis) {
            Ok(0) => return Err(ErrorKind::TimedOut.into()),
            Ok(_) => {}
            Err(nix::errno::Errno::EINTR) => return Err(ErrorKind::Interrupted.into()),
            Err(e) => return Err(e.into()),
        }
        // Readable, or hung up (then read returns 0: end of file).
        self.from_firmware.read(buf)
    }
}

impl Write for PipePort {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.to_firmware.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.to_firmware.flush()
    }
}

impl Port for PipePort {
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        self.read_timeout = timeout;
        Ok(())
    }
}
