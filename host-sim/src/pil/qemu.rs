//! QEMU as a child process: started with the firmware, the link on the semihosting pipes
//! ([`super::pipes`], the default) or on its first serial port (UART0) over a loopback TCP
//! socket or a pseudo-terminal, and killed on every path out (the guard's `Drop`).

use std::io::{Read, Write};
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use twinrotor_link::Message;

use super::error::{PilError, exit_meaning};
use super::firmware::Board;
use super::link::{FrameLink, Port};
use super::lockstep::{Answer, Hello, Status, Target};
use super::pin::CpuPin;
use super::pipes::{PipePaths, PipePort};
use super::target::{LinkTarget, Timeouts};

/// Which of the QEMU board's transports a run uses (the session above it is the same;
/// `pil --transport`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum QemuTransport {
    /// Whole frames over two named pipes with semihosting calls: ~20–50× faster round trips.
    #[default]
    Pipes,
    /// The emulated UART0 on a loopback TCP socket (the byte stream a board's UART gives).
    Uart,
}

/// How to start QEMU.
#[derive(Clone, Debug, PartialEq)]
pub struct QemuConfig {
    /// The executable (looked up on `PATH` if it has no directory part).
    pub program: PathBuf,
    /// The emulated board (QEMU machine and CPU; the firmware is built for its target).
    pub board: Board,
    /// Bound on starting QEMU and connecting to its serial socket.
    pub connect_timeout: Duration,
    /// Bounds of the link session.
    pub timeouts: Timeouts,
    /// The link's transport.
    pub transport: QemuTransport,
    /// Run QEMU and the host's lockstep thread on one CPU (see [`super::pin`]): ~5× faster
    /// round trips on the pipes.
    pub pin_cpu: bool,
}

impl Default for QemuConfig {
    fn default() -> Self {
        Self {
            program: "qemu-system-arm".into(),
            board: Board::default(),
            connect_timeout: Duration::from_secs(10),
            timeouts: Timeouts::PIL,
            transport: QemuTransport::default(),
            pin_cpu: true,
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
    /// QEMU with `elf`, UART0 on `serial` (a QEMU character device), `semihosting_args`
    /// appended to `-semihosting-config`.
    fn spawn(
        config: &QemuConfig,
        elf: &Path,
        serial: &str,
        semihosting_args: Option<&str>,
    ) -> Result<Self, PilError> {
        let mut semihosting = String::from("enable=on,target=native");
        if let Some(args) = semihosting_args {
            semihosting = format!("{semihosting},{args}");
        }
        let mut child = Command::new(&config.program)
            .args([
                "-cpu",
                config.board.cpu(),
                "-machine",
                config.board.machine(),
            ])
            .args(["-display", "none", "-monitor", "none"])
            .args(["-semihosting-config", &semihosting])
            .args(["-serial", serial])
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

/// QEMU with the firmware's UART0 on a pseudo-terminal: a serial device that `hil --port`
/// (or [`super::Plan::run_serial`]) talks to as to a board. QEMU is killed when dropped.
pub struct QemuPty {
    qemu: QemuProcess,
    path: String,
    _pin: Option<CpuPin>,
}

impl QemuPty {
    /// Start QEMU with `elf` and wait (at most `config.connect_timeout`) for the name of its
    /// pseudo-terminal.
    pub fn start(config: &QemuConfig, elf: &Path) -> Result<Self, PilError> {
        if !elf.is_file() {
            return Err(PilError::Config(format!(
                "firmware ELF {} does not exist",
                elf.display()
            )));
        }
        let mut qemu = QemuProcess::spawn(config, elf, "pty", None)?;
        let deadline = Instant::now() + config.connect_timeout;
        let path = loop {
            // QEMU: "char device redirected to /dev/pts/N (label serial0)".
            let output = qemu.output();
            if let Some(path) = output
                .split("redirected to ")
                .nth(1)
                .and_then(|rest| rest.split_whitespace().next())
            {
                break path.to_string();
            }
            if let Some(status) = qemu.wait_exit(Duration::ZERO) {
                return Err(qemu.exited_error(status, "before it opened its pseudo-terminal"));
            }
            if Instant::now() >= deadline {
                return Err(PilError::Timeout {
                    what: "QEMU to name its pseudo-terminal".into(),
                    after: config.connect_timeout,
                });
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let pin = config
            .pin_cpu
            .then(|| CpuPin::new(qemu.child.id()))
            .flatten();
        Ok(Self {
            qemu,
            path,
            _pin: pin,
        })
    }

    /// The pseudo-terminal's device path (`/dev/pts/N`).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Wait at most `timeout` for QEMU to exit; its exit code (`None`: still running, or
    /// killed by a signal).
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<Option<i32>> {
        self.qemu.wait_exit(timeout).map(|status| status.code())
    }
}

/// The host's end of the QEMU board's link.
pub enum QemuPort {
    /// UART0 over loopback TCP.
    Tcp(TcpStream),
    /// The semihosting pipes.
    Pipes(PipePort),
}

impl Read for QemuPort {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match self {
            Self::Tcp(s) => s.read(buf),
            Self::Pipes(p) => p.read(buf),
        }
    }
}

impl Write for QemuPort {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Self::Tcp(s) => s.write(buf),
            Self::Pipes(p) => p.write(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Self::Tcp(s) => s.flush(),
            Self::Pipes(p) => p.flush(),
        }
    }
}

impl Port for QemuPort {
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        match self {
            Self::Tcp(s) => Port::set_read_timeout(s, timeout),
            Self::Pipes(p) => p.set_read_timeout(timeout),
        }
    }
}

/// The firmware running in QEMU, as a lockstep [`Target`].
pub struct QemuTarget {
    // Field order: the link closes before QEMU is killed, the pipes' directory goes last.
    link: LinkTarget<QemuPort>,
    qemu: QemuProcess,
    close_timeout: Duration,
    _pipes: Option<PipePaths>,
    _pin: Option<CpuPin>,
}

impl QemuTarget {
    /// Start QEMU with `elf` and open its link on `config.transport` (retrying until
    /// `config.connect_timeout`).
    pub fn start(config: &QemuConfig, elf: &Path) -> Result<Self, PilError> {
        if !elf.is_file() {
            return Err(PilError::Config(format!(
                "firmware ELF {} does not exist (build it, or omit --firmware to build it)",
                elf.display()
            )));
        }
        match config.transport {
            QemuTransport::Pipes => Self::start_pipes(config, elf),
            QemuTransport::Uart => Self::start_tcp(config, elf),
        }
    }

    fn start_pipes(config: &QemuConfig, elf: &Path) -> Result<Self, PilError> {
        let pipes = PipePaths::create()?;
        let mut qemu = QemuProcess::spawn(config, elf, "null", Some(&pipes.semihosting_args()))?;
        let port = PipePort::open(&pipes, config.connect_timeout, || {
            match qemu.wait_exit(Duration::ZERO) {
                Some(status) => Err(qemu.exited_error(status, "before it opened its pipes")),
                None => Ok(()),
            }
        })?;
        // QEMU has set itself up (the firmware runs): all its threads exist now.
        let pin = config
            .pin_cpu
            .then(|| CpuPin::new(qemu.child.id()))
            .flatten();
        Ok(Self {
            link: LinkTarget::new(QemuPort::Pipes(port), config.timeouts, true),
            qemu,
            close_timeout: config.timeouts.close,
            _pipes: Some(pipes),
            _pin: pin,
        })
    }

    fn start_tcp(config: &QemuConfig, elf: &Path) -> Result<Self, PilError> {
        // A port taken between `free_port` and QEMU's bind makes QEMU exit: try another.
        let mut last_error = None;
        for _ in 0..3 {
            let port = free_port()?;
            let serial = format!("tcp:127.0.0.1:{port},server=on,wait=on,nodelay=on");
            let mut qemu = QemuProcess::spawn(config, elf, &serial, None)?;
            match Self::connect(&mut qemu, port, config.connect_timeout) {
                Ok(stream) => {
                    let pin = config
                        .pin_cpu
                        .then(|| CpuPin::new(qemu.child.id()))
                        .flatten();
                    let link = LinkTarget::new(QemuPort::Tcp(stream), config.timeouts, true);
                    return Ok(Self {
                        link,
                        qemu,
                        close_timeout: config.timeouts.close,
                        _pipes: None,
                        _pin: pin,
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
    pub fn link_mut(&mut self) -> &mut FrameLink<QemuPort> {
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

    fn request(&mut self, request: &Message) -> Result<Status, PilError> {
        self.link
            .request(request)
            .map_err(|e| self.explain(e, "while arming"))
    }

    fn param(&mut self, request: &Message) -> Result<Message, PilError> {
        self.link
            .param(request)
            .map_err(|e| self.explain(e, "at a parameter request"))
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
