//! QEMU as a child process: started with the firmware, its first serial port on a loopback TCP
//! socket, and killed on every path out (the guard's `Drop`).

use std::io::Read;
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use twinrotor_link::Message;

use super::error::{PilError, exit_meaning};
use super::link::FrameLink;
use super::lockstep::{Answer, Hello, Target};
use super::target::{LinkTarget, Timeouts};

/// How to start QEMU.
#[derive(Clone, Debug, PartialEq)]
pub struct QemuConfig {
    /// The executable (looked up on `PATH` if it has no directory part).
    pub program: PathBuf,
    /// Machine (`mps2-an386`: Cortex-M4F, the firmware's `qemu` board).
    pub machine: String,
    /// Bound on starting QEMU and connecting to its serial socket.
    pub connect_timeout: Duration,
    /// Bounds of the link session.
    pub timeouts: Timeouts,
}

impl Default for QemuConfig {
    fn default() -> Self {
        Self {
            program: "qemu-system-arm".into(),
            machine: "mps2-an386".into(),
            connect_timeout: Duration::from_secs(10),
            timeouts: Timeouts::PIL,
        }
    }
}

/// Bytes of QEMU output kept for error messages.
const OUTPUT_KEPT: usize = 4096;

/// A running QEMU; killed (and reaped) when dropped.
struct QemuProcess {
    child: Child,
    output: Arc<Mutex<String>>,
    readers: Vec<JoinHandle<()>>,
}

impl QemuProcess {
    fn spawn(config: &QemuConfig, elf: &Path, port: u16) -> Result<Self, PilError> {
        let serial = format!("tcp:127.0.0.1:{port},server=on,wait=on,nodelay=on");
        let mut child = Command::new(&config.program)
            .args(["-cpu", "cortex-m4", "-machine", &config.machine])
            .args(["-display", "none", "-monitor", "none"])
            .args(["-semihosting-config", "enable=on,target=native"])
            .args(["-serial", &serial])
            .arg("-kernel")
            .arg(elf)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound => PilError::QemuMissing {
                    program: config.program.display().to_string(),
                },
                _ => PilError::io(format!("starting {}", config.program.display()), e),
            })?;
        let output = Arc::new(Mutex::new(String::new()));
        let mut readers = Vec::new();
        let pipes: [Option<Box<dyn Read + Send>>; 2] = [
            child
                .stdout
                .take()
                .map(|p| Box::new(p) as Box<dyn Read + Send>),
            child
                .stderr
                .take()
                .map(|p| Box::new(p) as Box<dyn Read + Send>),
        ];
        for mut pipe in pipes.into_iter().flatten() {
            let output = Arc::clone(&output);
            readers.push(std::thread::spawn(move || {
                let mut chunk = [0u8; 512];
                while let Ok(n) = pipe.read(&mut chunk) {
                    if n == 0 {
                        break;
                    }
                    if let Ok(mut out) = output.lock() {
                        out.push_str(&String::from_utf8_lossy(&chunk[..n]));
                        if out.len() > OUTPUT_KEPT {
                            let cut = out.len() - OUTPUT_KEPT;
                            let cut = (cut..out.len())
                                .find(|&i| out.is_char_boundary(i))
                                .unwrap_or(out.len());
                            out.drain(..cut);
                        }
                    }
                }
            }));
        }
        Ok(Self {
            child,
            output,
            readers,
        })
    }

    /// QEMU's output so far (the informational "waiting for connection" line removed).
    fn output(&self) -> String {
        let text = self.output.lock().map(|s| s.clone()).unwrap_or_default();
        text.lines()
            .filter(|l| !l.contains("QEMU waiting for connection"))
            .collect::<Vec<_>>()
            .join("\n")
    }

    fn try_status(&mut self) -> Option<ExitStatus> {
        self.child.try_wait().ok().flatten()
    }

    /// Wait at most `timeout` for QEMU to exit.
    fn wait_exit(&mut self, timeout: Duration) -> Option<ExitStatus> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(status) = self.try_status() {
                // Let the readers collect the last output.
                for reader in self.readers.drain(..) {
                    let _ = reader.join();
                }
                return Some(status);
            }
            if Instant::now() >= deadline {
                return None;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    fn exited_error(&mut self, status: ExitStatus, during: &str) -> PilError {
        PilError::FirmwareExited {
            code: status.code(),
            meaning: exit_meaning(status.code()),
            during: during.to_string(),
            output: self.output(),
        }
    }
}

impl Drop for QemuProcess {
    fn drop(&mut self) {
        if self.try_status().is_none() {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
        for reader in self.readers.drain(..) {
            let _ = reader.join();
        }
    }
}

/// Check that `program` runs (`--version`); [`PilError::QemuMissing`] if it is not found.
pub fn probe(program: &Path) -> Result<(), PilError> {
    Command::new(program)
        .arg("--version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|_| ())
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => PilError::QemuMissing {
                program: program.display().to_string(),
            },
            _ => PilError::io(format!("starting {}", program.display()), e),
        })
}

/// A port on the loopback interface that was free a moment ago.
fn free_port() -> Result<u16, PilError> {
    let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, 0))
        .map_err(|e| PilError::io("finding a free TCP port", e))?;
    listener
        .local_addr()
        .map(|a| a.port())
        .map_err(|e| PilError::io("finding a free TCP port", e))
}

/// The firmware running in QEMU, as a lockstep [`Target`].
pub struct QemuTarget {
    // Field order: the link closes before QEMU is killed.
    link: LinkTarget<TcpStream>,
    qemu: QemuProcess,
    close_timeout: Duration,
}

impl QemuTarget {
    /// Start QEMU with `elf` and connect to its serial port (retrying until
    /// `config.connect_timeout`).
    pub fn start(config: &QemuConfig, elf: &Path) -> Result<Self, PilError> {
        if !elf.is_file() {
            return Err(PilError::Config(format!(
                "firmware ELF {} does not exist (build it, or omit --firmware to build it)",
                elf.display()
            )));
        }
        // A port taken between `free_port` and QEMU's bind makes QEMU exit: try another.
        let mut last_error = None;
        for _ in 0..3 {
            let port = free_port()?;
            let mut qemu = QemuProcess::spawn(config, elf, port)?;
            match Self::connect(&mut qemu, port, config.connect_timeout) {
                Ok(stream) => {
                    let link = LinkTarget::new(stream, config.timeouts, true);
                    return Ok(Self {
                        link,
                        qemu,
                        close_timeout: config.timeouts.close,
                    });
                }
                Err(e @ PilError::FirmwareExited { .. })
                    if qemu.output().contains("Address already in use") =>
                {
                    last_error = Some(e);
                }
                Err(e) => return Err(e),
            }
        }
        Err(last_error.unwrap_or_else(|| PilError::Config("no free TCP port for QEMU".into())))
    }

    fn connect(
        qemu: &mut QemuProcess,
        port: u16,
        timeout: Duration,
    ) -> Result<TcpStream, PilError> {
        let addr = SocketAddr::from((Ipv4Addr::LOCALHOST, port));
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(status) = qemu.wait_exit(Duration::ZERO) {
                return Err(qemu.exited_error(status, "before its serial port was connected"));
            }
            match TcpStream::connect_timeout(&addr, Duration::from_millis(200)) {
                Ok(stream) => {
                    stream
                        .set_nodelay(true)
                        .map_err(|e| PilError::io("setting TCP_NODELAY", e))?;
                    return Ok(stream);
                }
                Err(_) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(20));
                }
                Err(e) => {
                    return Err(PilError::Timeout {
                        what: format!("QEMU's serial port on {addr} (last error: {e})"),
                        after: timeout,
                    });
                }
            }
        }
    }

    /// The frame link, for tests that talk to the firmware directly.
    pub fn link_mut(&mut self) -> &mut FrameLink<TcpStream> {
        self.link.link_mut()
    }

    /// Wait at most `timeout` for QEMU to exit; its exit code (`None`: still running, or
    /// killed by a signal).
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<Option<i32>> {
        self.qemu.wait_exit(timeout).map(|status| status.code())
    }

    /// Replace a link error by the firmware's exit, if QEMU has exited (the usual cause).
    fn explain(&mut self, error: PilError, during: &str) -> PilError {
        let exited = matches!(
            error,
            PilError::Closed { .. } | PilError::Timeout { .. } | PilError::Io { .. }
        );
        let wait = if exited {
            Duration::from_millis(500)
        } else {
            Duration::ZERO
        };
        match self.qemu.wait_exit(wait) {
            Some(status) => self.qemu.exited_error(status, during),
            None => error,
        }
    }
}

impl Target for QemuTarget {
    fn start(&mut self) -> Result<Hello, PilError> {
        self.link
            .start()
            .map_err(|e| self.explain(e, "before sending Hello"))
    }

    fn exchange(&mut self, measurement: &Message) -> Result<Answer, PilError> {
        self.link.exchange(measurement).map_err(|e| {
            let during = format!("in period {}", measurement.seq().unwrap_or_default());
            self.explain(e, &during)
        })
    }

    fn finish(&mut self) -> Result<(), PilError> {
        self.link.finish().map_err(|e| self.explain(e, "at Stop"))?;
        match self.qemu.wait_exit(self.close_timeout) {
            Some(status) if status.success() => Ok(()),
            Some(status) => Err(self.qemu.exited_error(status, "at Stop")),
            None => Err(PilError::Timeout {
                what: "QEMU to exit after Stop".into(),
                after: self.close_timeout,
            }),
        }
    }
}
