//! Board `qemu`: the Cortex-M4F of QEMU's `mps2-an386` machine.
//!
//! The sensor and the actuators are the link, on one of two transports:
//! - **UART** (default): CMSDK UART0, QEMU's first `-serial` (a TCP socket, a pseudo-terminal
//!   for `hil`). SysTick (core clock, 25 MHz of virtual time) paces the `Hello` repeats and is
//!   the idle watchdog.
//! - **Semihosting pipes** (`pil`): when the semihosting command line is
//!   `pil-pipes <host-to-firmware> <firmware-to-host>`, whole frames go through two host named
//!   pipes with `SYS_READ`/`SYS_WRITE`. QEMU's UART model takes one byte per pass of its main
//!   loop (about 2 ms per lockstep round trip); a semihosting call moves a frame at once
//!   (tens of µs). A blocked `SYS_READ` stops the core, so the host's end of file, not SysTick,
//!   ends a run whose host died.
//!
//! This file only moves bytes: the session above the transport is the runtime's event-driven
//! driver (`twinrotor_runtime::Driver`, in lockstep, on the blocking loop `run_link`): the
//! decoder, the `Hello` repeats, the link watchdog and `Stop` live there. The run ends through
//! semihosting with an [`Exit`] code, so the host sees why.

use core::ptr::{read_volatile, write_volatile};

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use twinrotor_core::Controller;
use twinrotor_core::antiwindup::ConfigError;
use twinrotor_link::{ControllerId, Message};
use twinrotor_runtime::build::Params;
use twinrotor_runtime::{
    ArmingConfig, Driver, Exit, LinkSensor, NoMotors, Serial, Session, run_link, send,
};

use crate::config::Rig;

/// CMSDK APB UART0 of the mps2-an386 (see `docs/toolchain.md` §Processor in the loop).
const UART0: usize = 0x4000_4000;
const DATA: usize = UART0;
const STATE: usize = UART0 + 0x4;
const CTRL: usize = UART0 + 0x8;
const BAUDDIV: usize = UART0 + 0x10;
const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;
const INTCLEAR: usize = UART0 + 0xC;
const CTRL_TX_ENABLE: u32 = 1 << 0;
const CTRL_RX_ENABLE: u32 = 1 << 1;
const CTRL_RX_INTERRUPT: u32 = 1 << 3;
const INT_RX: u32 = 1 << 1;

/// The UART0 receive interrupt: IRQ 0 of the mps2-an386 (QEMU `hw/arm/mps2.c`).
#[derive(Clone, Copy)]
struct Uart0Rx;

// SAFETY: 0 is a valid device interrupt number of this machine.
unsafe impl cortex_m::interrupt::InterruptNumber for Uart0Rx {
    fn number(self) -> u16 {
        0
    }
}

/// UART status polls before the core goes to sleep in `WFI` to wait for a byte.
const SPIN_POLLS: u32 = 20_000;

/// SysTick reload: 2.5 million cycles of 40 ns = 0.1 s, the quiet interval after which the
/// session repeats its `Hello`.
const QUIET_CYCLES: u32 = 2_500_000;

/// Quiet intervals in a row without a byte before [`Exit::Idle`]: 10 s, so a firmware whose
/// host died does not spin for ever.
const IDLE_INTERVALS: u32 = 100;

fn read(addr: usize) -> u32 {
    // SAFETY: a register of UART0, always mapped on this machine; reads have no side effect
    // except DATA's (pops the received byte, which is the intent).
    unsafe { read_volatile(addr as *const u32) }
}

fn write(addr: usize, value: u32) {
    // SAFETY: a register of UART0, always mapped on this machine.
    unsafe { write_volatile(addr as *mut u32, value) }
}

/// UART0 with a SysTick quiet interval and watchdog on receive.
///
/// A wait polls the UART for a while (the rest of a frame follows within microseconds), then
/// sleeps in `WFI` with interrupts masked (PRIMASK): the UART receive interrupt and SysTick only
/// wake the core, no handler runs. A QEMU whose host is gone then idles instead of spinning
/// until the watchdog ends it.
pub struct Uart0 {
    syst: SYST,
    quiet_intervals: u32,
}

impl Uart0 {
    /// Enable UART0 with its receive interrupt (QEMU ignores the baud rate, but a divider below
    /// 16 is invalid), mask interrupts, and start SysTick from the core clock.
    pub fn new(mut syst: SYST) -> Self {
        cortex_m::interrupt::disable();
        write(BAUDDIV, 217); // 25 MHz / 115 200 Bd
        write(CTRL, CTRL_TX_ENABLE | CTRL_RX_ENABLE | CTRL_RX_INTERRUPT);
        // SAFETY: interrupts are masked by PRIMASK: enabling the line only lets it end WFI.
        unsafe { cortex_m::peripheral::NVIC::unmask(Uart0Rx) };
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(QUIET_CYCLES - 1);
        syst.clear_current();
        syst.enable_interrupt();
        syst.enable_counter();
        Self {
            syst,
            quiet_intervals: 0,
        }
    }

    fn take_byte(&mut self) -> Option<u8> {
        (read(STATE) & STATE_RX_FULL != 0).then(|| {
            self.quiet_intervals = 0;
            read(DATA) as u8
        })
    }
}

impl Serial for Uart0 {
    fn read_byte(&mut self) -> Result<Option<u8>, Exit> {
        // Within a frame the next byte is microseconds away: poll first, sleep only after.
        for _ in 0..SPIN_POLLS {
            if let Some(byte) = self.take_byte() {
                return Ok(Some(byte));
            }
        }
        loop {
            if let Some(byte) = self.take_byte() {
                return Ok(Some(byte));
            }
            if self.syst.has_wrapped() {
                self.quiet_intervals += 1;
                if self.quiet_intervals > IDLE_INTERVALS {
                    return Err(Exit::Idle);
                }
                return Ok(None);
            }
            // A byte that arrived since the check above has pended the interrupt already, so
            // WFI returns at once; the state is re-checked before the next sleep.
            cortex_m::asm::wfi();
            write(INTCLEAR, INT_RX);
            cortex_m::peripheral::NVIC::unpend(Uart0Rx);
            cortex_m::peripheral::SCB::clear_pendst();
        }
    }

    fn write_all(&mut self, bytes: &[u8]) {
        for &byte in bytes {
            while read(STATE) & STATE_TX_FULL != 0 {}
            write(DATA, u32::from(byte));
        }
    }

    // `quiet_interval_us` stays 0: a lockstep run in emulation has no real-time contract (a
    // busy host must not count as a lost link); link loss is a gap in the sequence numbers.
}

mod semihosting {
    //! The few semihosting calls the pipe transport needs (numbers of the Arm semihosting
    //! specification).
    pub const SYS_OPEN: usize = 0x01;
    pub const SYS_WRITE: usize = 0x05;
    pub const SYS_READ: usize = 0x06;
    pub const SYS_GET_CMDLINE: usize = 0x15;
    /// `SYS_OPEN` modes (fopen strings "rb" and "wb").
    pub const MODE_READ: usize = 1;
    pub const MODE_WRITE: usize = 5;

    /// One semihosting call with a parameter block.
    pub fn call<const N: usize>(nr: usize, block: &[usize; N]) -> usize {
        // SAFETY: every caller passes the parameter block its call number expects; the buffers
        // it points to live for the duration of the call (semihosting is synchronous).
        unsafe { cortex_m_semihosting::syscall(nr, block) }
    }

    /// One semihosting call whose parameter block the host writes back into.
    pub fn call_mut<const N: usize>(nr: usize, block: &mut [usize; N]) -> usize {
        // SAFETY: as for `call`; the pointer comes from a unique borrow, so the host may write
        // through it.
        unsafe { cortex_m_semihosting::syscall1(nr, block.as_mut_ptr() as usize) }
    }
}

/// Longest semihosting command line the pipe transport reads.
const CMDLINE_LEN: usize = 512;

/// Whole frames over two host named pipes through semihosting (see the module docs).
pub struct Pipes {
    from_host: usize,
    to_host: usize,
    buf: [u8; 64],
    start: usize,
    end: usize,
}

impl Pipes {
    /// The pipes named by a `pil-pipes IN OUT` semihosting command line, opened in that order
    /// (each open blocks until the host opens the other end), or `None` if the command line is
    /// anything else.
    pub fn from_cmdline() -> Option<Self> {
        let mut text = [0u8; CMDLINE_LEN];
        let mut block = [text.as_mut_ptr() as usize, text.len()];
        // The block points to `text` and its length; the host writes the command line and its
        // length back.
        let failed = semihosting::call_mut(semihosting::SYS_GET_CMDLINE, &mut block) != 0;
        if failed {
            return None;
        }
        let text = text.get(..block[1].min(CMDLINE_LEN))?;
        let mut words = text.split(|&b| b == b' ').filter(|w| !w.is_empty());
        if words.next()? != b"pil-pipes" {
            return None;
        }
        let from_host = open(words.next()?, semihosting::MODE_READ)?;
        let to_host = open(words.next()?, semihosting::MODE_WRITE)?;
        Some(Self {
            from_host,
            to_host,
            buf: [0; 64],
            start: 0,
            end: 0,
        })
    }
}

/// `SYS_OPEN` of `path` (not NUL-terminated in the command line: copied with a NUL).
fn open(path: &[u8], mode: usize) -> Option<usize> {
    let mut name = [0u8; CMDLINE_LEN + 1];
    name.get_mut(..path.len())?.copy_from_slice(path);
    let handle = semihosting::call(
        semihosting::SYS_OPEN,
        &[name.as_ptr() as usize, mode, path.len()],
    );
    (handle != usize::MAX).then_some(handle)
}

impl Serial for Pipes {
    fn read_byte(&mut self) -> Result<Option<u8>, Exit> {
        if self.start == self.end {
            let len = self.buf.len();
            let not_read = semihosting::call(
                semihosting::SYS_READ,
                &[self.from_host, self.buf.as_mut_ptr() as usize, len],
            );
            // All of it unread: end of file (the host closed its end), or an error.
            if not_read >= len {
                return Err(Exit::Idle);
            }
            self.start = 0;
            self.end = len - not_read;
        }
        let byte = self.buf.get(self.start).copied();
        self.start += 1;
        Ok(byte)
    }

    fn write_all(&mut self, bytes: &[u8]) {
        semihosting::call(
            semihosting::SYS_WRITE,
            &[self.to_host, bytes.as_ptr() as usize, bytes.len()],
        );
    }
}

/// End QEMU with `exit`'s code (semihosting `SYS_EXIT_EXTENDED`, which QEMU turns into its
/// process exit status; plain `SYS_EXIT` only knows success and failure).
pub fn exit(exit: Exit) -> ! {
    const SYS_EXIT_EXTENDED: usize = 0x20;
    const ADP_STOPPED_APPLICATION_EXIT: usize = 0x2_0026;
    semihosting::call(
        SYS_EXIT_EXTENDED,
        &[ADP_STOPPED_APPLICATION_EXIT, exit.code() as usize],
    );
    // Only reached if a debugger resumed the core: stop it for good.
    cortex_m::asm::udf()
}

/// Run `controller` on `serial` to the end of the session (a rejected configuration sends
/// `Stop{FAULT}` instead).
fn session<C: Controller>(
    serial: &mut impl Serial,
    controller: Result<C, ConfigError>,
    params: Option<Params<C>>,
    id: ControllerId,
    rig: &Rig,
    checksum: u32,
) -> Exit {
    let stop_fault = Message::Stop {
        reason: twinrotor_link::StopReason::FAULT,
    };
    let (Ok(controller), Some(sensor)) = (controller, LinkSensor::new(rig)) else {
        cortex_m_semihosting::hprintln!("controller or rig configuration rejected");
        send(&mut |bytes: &[u8]| serial.write_all(bytes), &stop_fault);
        return Exit::Config;
    };
    let session = Session::new(
        sensor,
        controller,
        NoMotors,
        id,
        rig,
        checksum,
        ArmingConfig::DEFAULT,
    )
    .with_table(params);
    // One `Hello` per quiet interval until the host answers.
    run_link(serial, &mut Driver::lockstep(session, 1))
}

/// The PIL firmware: the link session on the semihosting pipes if the command line names them,
/// else on UART0, until the host stops it.
/// `checksum` is the build's (the rig constants, number format and DILQRC gains); with a
/// parameter table `params` the host's `Arm` carries the table's, which continues it.
pub fn run<C: Controller>(
    controller: Result<C, ConfigError>,
    params: Option<Params<C>>,
    id: ControllerId,
    rig: &Rig,
    checksum: u32,
) -> ! {
    let Some(peripherals) = cortex_m::Peripherals::take() else {
        exit(Exit::Panic)
    };
    let end = match Pipes::from_cmdline() {
        Some(mut pipes) => session(&mut pipes, controller, params, id, rig, checksum),
        None => session(
            &mut Uart0::new(peripherals.SYST),
            controller,
            params,
            id,
            rig,
            checksum,
        ),
    };
    exit(end)
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    cortex_m_semihosting::hprintln!("firmware panic: {}", info);
    exit(Exit::Panic)
}
