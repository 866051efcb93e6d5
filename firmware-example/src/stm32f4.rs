//! Board `stm32f4`: NUCLEO-F401RE (STM32F401RET6, 84 MHz from the HSI, 512 KiB flash, 96 KiB
//! RAM), with stm32f4xx-hal 0.23, an RTIC 2 application.
//!
//! | function                    | peripheral       | pins (Arduino header)                 |
//! |-----------------------------|------------------|---------------------------------------|
//! | motor PWM, `[actuator] pwm_frequency_hz` | TIM2 CH1 / CH2 | PA0 (A0) first motor, PA1 (A1) second |
//! | motor direction             | GPIO push-pull   | PA8 (D7) first, PB10 (D6) second      |
//! | encoder, first axis         | TIM3 encoder     | PA6 (D12) / PA7 (D11)                 |
//! | encoder, second axis        | TIM4 encoder     | PB6 (D10) / PB7 (morpho CN7-21)       |
//! | control / session task      | TIM5 update      | —                                     |
//! | hardware watchdog (50 ms)   | IWDG, fed by TIM5 | —                                    |
//! | link to the host, 921 600 Bd| USART2 task      | PA2 / PA3 (ST-LINK virtual COM port)  |
//! | user button (standalone)    | GPIO input       | PC13 (B1)                             |
//! | log                         | defmt over RTT   | SWD (probe-rs)                        |
//!
//! This file only moves bytes and runs timers; the session (decoder, `Hello` repeats, link
//! watchdog, arming, control tick, `Stop`) is `twinrotor_runtime::Driver`, the same code the
//! QEMU board and the host's prediction run.
//!
//! Tasks (RTIC 2, no software tasks, no shared resources: every resource is one task's local,
//! and the two tasks meet only at two lock-free single-producer single-consumer queues):
//!
//! | task      | bound to | priority | does                                                   |
//! |-----------|----------|----------|--------------------------------------------------------|
//! | `usart2`  | USART2   | 2        | received bytes → `received` queue; `transmit` queue → USART; pends `control` at a frame's end |
//! | `control` | TIM5     | 1        | `received` → driver; on TIM5's update: IWDG feed, one driver period (rig: the control tick) |
//! | idle      | —        | 0        | sleeps (RTIC's default idle)                           |
//!
//! The F401's USART holds one received byte and has no FIFO, so it overruns if a byte is not
//! read within one byte time (10.9 µs at 921 600 Bd): `usart2` preempts `control` (control tick
//! included) at any point: after `init` no code of this application or of RTIC masks
//! interrupts (no lock exists); only a defmt log statement does (defmt-rtt; measured in
//! `README.md`, and compiled in only for the failsafe message unless `DEFMT_LOG` asks). The
//! control task's frames go into the `transmit` queue and it pends `usart2`, which writes
//! while the USART's transmit register is empty and then waits for its TXE interrupt.
//!
//! Modes (cargo features; see `README.md`):
//! - **rig** (default): TIM5 runs the control loop at the controller's period on the encoders
//!   and the motors; the host streams `Measurement` frames whose reference the loop follows
//!   (their counts are ignored); the first tick on each measurement answers it.
//! - **`hil`**: the host plant's counts replace the encoders; each `Measurement` runs one tick
//!   as soon as it is received (lockstep) and is answered; the motors are driven all the same.
//!   TIM5's period is the link watchdog while armed.
//! - **`standalone`**: no host; the button arms and disarms, the loop follows the rig file's
//!   profile ([`crate::standalone`]).
//! - **`emulated`** (with `hil`, for QEMU's `netduinoplus2`): the clock tree only; see
//!   [`clocks`].
//!
//! Safe state: the board starts **disarmed** (motors off) and drives the motors only after the
//! host's `Arm` (`twinrotor_runtime::arming`); a link loss or a latched control-loop fault is a
//! failsafe (motors off at once, logged). `Stop` from the host, or too many bad frames, stops
//! the motors and resets the MCU. The H-bridge inputs need pull-downs so that they stay off
//! during reset.

use defmt_rtt as _;
use heapless::spsc::{Consumer, Producer};
use panic_probe as _;
use stm32f4xx_hal::gpio::{Output, PA8, PB10, PushPull};
use stm32f4xx_hal::pac::{TIM2, TIM5, USART2};
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::serial::{Rx, Tx, TxISR, TxListen};
use stm32f4xx_hal::timer::{CounterHz, PwmChannel};
use stm32f4xx_hal::watchdog::IndependentWatchdog;
use twinrotor_core::hw::{HBridgePair, QuadratureCounter};
use twinrotor_link::ArmState;
use twinrotor_runtime::{Driver, Exit, Sink};

use crate::controllers::Selected;

/// Independent watchdog timeout, ms: five of the slowest rig's 10 ms periods without a TIM5
/// period reset the MCU.
pub const WATCHDOG_MS: u32 = 50;

/// Periods between two `Hello`s until the host's first frame (at 1 ms: 0.1 s).
pub const HELLO_REPEAT_TICKS: u32 = 100;

/// The link baud rate (`twinrotor-sim hil --baud`'s default).
pub const BAUD: u32 = 921_600;

/// Bytes the transmit queue holds: several of the longest frames.
pub const TX_QUEUE_LEN: usize = 4 * twinrotor_link::MAX_FRAME_LEN;

/// Entries the receive queue holds: several of the longest frames (the control task empties
/// it at every frame end and every period).
pub const RX_QUEUE_LEN: usize = 4 * twinrotor_link::MAX_FRAME_LEN;

/// The clock tree: the only difference between the NUCLEO build and the `emulated` one.
pub mod clocks {
    #[cfg(not(feature = "emulated"))]
    use stm32f4xx_hal::prelude::*;
    use stm32f4xx_hal::rcc::Config;

    /// The NUCLEO: SYSCLK 84 MHz from the 16 MHz HSI through the PLL (the F401's maximum);
    /// APB1 (USART2, TIM2..TIM5) at 42 MHz, its timers at 84 MHz.
    #[cfg(not(feature = "emulated"))]
    pub fn config() -> Config {
        Config::hsi().sysclk(84.MHz())
    }

    /// `emulated` (QEMU `netduinoplus2`, which has no RCC model: its registers read 0, so the
    /// PLL-ready flag never sets and `freeze` would wait for it for ever):
    /// - `Config::hsi()` with no `sysclk`: SYSCLK stays on the 16 MHz HSI, the reset clock,
    ///   so `freeze` enables no PLL and waits for no ready flag;
    /// - everything derived from it follows from the same HAL code: the USART2 divisor for
    ///   921 600 Bd (QEMU ignores the baud rate), the TIM5 prescaler for the control period
    ///   (QEMU's timer model runs at its own rate whatever the prescaler), TIM2's PWM period.
    ///
    /// Nothing else differs: the same tasks, priorities, queues, session and IWDG code.
    #[cfg(feature = "emulated")]
    pub fn config() -> Config {
        Config::hsi()
    }
}

/// A 16-bit timer in encoder mode (auto-reload 0xFFFF, as `QuadratureCounter` requires).
pub struct TimerEncoder<TIM: stm32f4xx_hal::qei::Instance>(stm32f4xx_hal::qei::Qei<TIM>);

impl<TIM> QuadratureCounter for TimerEncoder<TIM>
where
    TIM: stm32f4xx_hal::qei::Instance<Width = u16>,
{
    type Error = core::convert::Infallible;

    fn count(&mut self) -> Result<u16, Self::Error> {
        Ok(self.0.count())
    }
}

/// The motors: sign-magnitude H-bridges, PWM magnitude on TIM2, direction pins.
pub type Motors = HBridgePair<
    PwmChannel<TIM2, 0>,
    PA8<Output<PushPull>>,
    PwmChannel<TIM2, 1>,
    PB10<Output<PushPull>>,
>;

/// The angle sensor: the encoders on TIM3/TIM4, or in HIL the host's counts.
#[cfg(not(feature = "hil"))]
pub type Sensor = twinrotor_core::hw::EncoderPair<
    TimerEncoder<stm32f4xx_hal::pac::TIM3>,
    TimerEncoder<stm32f4xx_hal::pac::TIM4>,
>;
/// The angle sensor: the encoders on TIM3/TIM4, or in HIL the host's counts.
#[cfg(feature = "hil")]
pub type Sensor = twinrotor_runtime::LinkSensor;

/// One entry of the receive queue: a byte, or `None` where bytes were lost (an overrun,
/// framing or noise error, or a full queue).
pub type Item = Option<u8>;

/// What the `usart2` task owns: the USART's two halves and its ends of the queues.
pub struct Uart {
    tx: Tx<USART2>,
    rx: Rx<USART2>,
    received: Producer<'static, Item>,
    transmit: Consumer<'static, u8>,
    /// Bytes were lost and no `None` entry could be queued yet (the queue was full).
    lost: bool,
}

impl Uart {
    /// Move the received bytes into the queue and queued bytes into the USART; whether the
    /// control task has work (a frame ended, or bytes were lost).
    fn serve(&mut self) -> bool {
        let mut wake = false;
        loop {
            let item = match self.rx.read() {
                Ok(byte) => Some(byte),
                Err(stm32f4xx_hal::nb::Error::WouldBlock) => break,
                // Overrun, framing or noise error: bytes were lost, so was (part of) a frame.
                Err(stm32f4xx_hal::nb::Error::Other(_)) => None,
            };
            wake |= item.is_none_or(|byte| byte == twinrotor_link::DELIMITER);
            if self.lost && self.received.enqueue(None).is_ok() {
                self.lost = false;
            }
            if self.lost || self.received.enqueue(item).is_err() {
                // Full: a `None` goes in as soon as there is room.
                self.lost = true;
                wake = true;
            }
        }
        while self.tx.is_tx_empty() {
            let Some(byte) = self.transmit.dequeue() else {
                break;
            };
            let _ = self.tx.write(byte);
        }
        if self.transmit.is_empty() {
            self.tx.unlisten();
        } else {
            self.tx.listen();
        }
        wake
    }
}

/// The control task's byte sink: whole frames into the transmit queue, then `usart2` pended.
pub struct Link {
    transmit: Producer<'static, u8>,
    /// Frames dropped because the transmit queue was full.
    dropped: u32,
}

impl Sink for Link {
    fn write_all(&mut self, bytes: &[u8]) {
        // Only this task adds to the queue: room checked once stays.
        if self.transmit.capacity() - self.transmit.len() < bytes.len() {
            self.dropped = self.dropped.saturating_add(1);
            return;
        }
        for &byte in bytes {
            let _ = self.transmit.enqueue(byte);
        }
        rtic::pend(stm32f4xx_hal::pac::Interrupt::USART2);
    }
}

/// What the `control` task owns.
pub struct Board {
    driver: Driver<Sensor, Selected, Motors>,
    received: Consumer<'static, Item>,
    link: Link,
    timer: CounterHz<TIM5>,
    /// Fed every TIM5 period: if the control task stops running (a hang, an interrupt storm),
    /// it resets the MCU, which restarts disarmed with the motors off.
    watchdog: IndependentWatchdog,
    /// The arming state last logged.
    logged: ArmState,
    /// Standalone: the button (B1, PC13: low while pressed) and the mode's state.
    #[cfg(feature = "standalone")]
    standalone: (
        stm32f4xx_hal::gpio::PC13<stm32f4xx_hal::gpio::Input>,
        crate::standalone::Standalone,
    ),
}

impl Board {
    /// One run of the task: the bytes received so far, then the period if the timer's update
    /// is due (a run that `usart2` pended for a frame has none).
    fn serve(&mut self) {
        while let Some(item) = self.received.dequeue() {
            let done = match item {
                Some(byte) => self.driver.bytes(&[byte], &mut self.link),
                None => self.driver.lost(&mut self.link),
            };
            if let Err(exit) = done {
                self.end(exit);
            }
        }
        if self.timer.wait().is_ok() {
            self.watchdog.feed();
            #[cfg(feature = "standalone")]
            {
                let (pin, standalone) = &mut self.standalone;
                standalone.period(self.driver.session_mut(), pin.is_low());
            }
            #[cfg(not(feature = "standalone"))]
            if let Err(exit) = self.driver.period(&mut self.link) {
                self.end(exit);
            }
        }
        self.log_state();
    }

    /// Log each change of the arming state once (with the failsafe's cause).
    fn log_state(&mut self) {
        let session = self.driver.session();
        let arming = session.arming();
        if arming.state() == self.logged {
            return;
        }
        self.logged = arming.state();
        match arming.state() {
            ArmState::Failsafe => defmt::error!(
                "failsafe (motors off): {}; loop fault {}",
                arming.reason().as_str(),
                session.control().fault()
            ),
            state => defmt::info!("arming state {}", state),
        }
    }

    /// End the session: motors off, `Stop` if due (sent out by `usart2` before the reset),
    /// then reset the MCU.
    fn end(&mut self, exit: Exit) -> ! {
        let _ = self.driver.finish(exit, &mut self.link);
        // `usart2` preempts this loop and empties the queue (a few frames at most).
        while !self.link.transmit.is_empty() {
            rtic::pend(stm32f4xx_hal::pac::Interrupt::USART2);
        }
        defmt::info!(
            "session ended: {}; frames dropped {}",
            exit,
            self.link.dropped
        );
        cortex_m::peripheral::SCB::sys_reset()
    }
}

/// The RTIC application (see the module docs for its tasks).
#[rtic::app(device = stm32f4xx_hal::pac, peripherals = true)]
mod app {
    use heapless::spsc::Queue;
    use stm32f4xx_hal::prelude::*;
    use stm32f4xx_hal::timer::Event;
    use stm32f4xx_hal::watchdog::IndependentWatchdog;
    use twinrotor_link::ArmState;
    use twinrotor_runtime::{ArmingConfig, Driver, Session};

    use super::{
        BAUD, Board, HELLO_REPEAT_TICKS, Item, Link, RX_QUEUE_LEN, TX_QUEUE_LEN, Uart, WATCHDOG_MS,
        clocks,
    };
    use crate::controllers::{
        SELECTED_ID, SELECTED_RIG, build_checksum, selected, selected_params,
    };

    #[shared]
    struct Shared {}

    #[local]
    struct Local {
        uart: Uart,
        board: Board,
    }

    #[init(local = [
        received: Queue<Item, RX_QUEUE_LEN> = Queue::new(),
        transmit: Queue<u8, TX_QUEUE_LEN> = Queue::new(),
    ])]
    fn init(cx: init::Context) -> (Shared, Local) {
        let rig = &SELECTED_RIG;
        let dp = cx.device;
        let mut rcc = dp.RCC.freeze(clocks::config());
        let gpioa = dp.GPIOA.split(&mut rcc);
        let gpiob = dp.GPIOB.split(&mut rcc);

        // Motors: PWM magnitude + direction pin, sign-magnitude H-bridges.
        let (_pwm, (ch1, ch2, ..)) = dp.TIM2.pwm_hz(rig.pwm_hz.Hz(), &mut rcc);
        let mut pwm1 = ch1.with(gpioa.pa0);
        let mut pwm2 = ch2.with(gpioa.pa1);
        pwm1.enable();
        pwm2.enable();
        // The mapping (rig limits, direction level) is `twinrotor_runtime::pins`, host-tested.
        let Some(motors) = twinrotor_runtime::pins::motors(
            rig,
            (pwm1, gpioa.pa8.into_push_pull_output()),
            (pwm2, gpiob.pb10.into_push_pull_output()),
        ) else {
            panic!("invalid motor limits")
        };

        // Angles: the rig's encoders, or the host's counts (HIL).
        #[cfg(not(feature = "hil"))]
        let sensor = {
            use stm32f4xx_hal::qei::Qei;
            let first = super::TimerEncoder(Qei::new(dp.TIM3, (gpioa.pa6, gpioa.pa7), &mut rcc));
            let second = super::TimerEncoder(Qei::new(dp.TIM4, (gpiob.pb6, gpiob.pb7), &mut rcc));
            rig.encoders(first, second)
        };
        #[cfg(feature = "hil")]
        let sensor = twinrotor_runtime::LinkSensor::new(rig);
        let Some(sensor) = sensor else {
            panic!("invalid rate filter constants")
        };
        let controller = match selected() {
            Ok(c) => c,
            Err(e) => panic!("controller configuration rejected: {:?}", e),
        };
        let session = Session::new(
            sensor,
            controller,
            motors,
            SELECTED_ID,
            rig,
            build_checksum(),
            ArmingConfig::DEFAULT,
        )
        .with_table(selected_params());
        #[cfg(feature = "hil")]
        let mut driver = Driver::lockstep(session, HELLO_REPEAT_TICKS);
        #[cfg(not(feature = "hil"))]
        let mut driver = Driver::rig(session, HELLO_REPEAT_TICKS);

        // Link: USART2, receive interrupt on (standalone: silent).
        let serial = match dp
            .USART2
            .serial::<u8>((gpioa.pa2, gpioa.pa3), BAUD.bps(), &mut rcc)
        {
            Ok(serial) => serial,
            Err(_) => panic!("USART2 configuration"),
        };
        let (tx, mut rx) = serial.split();
        let (received_in, received_out) = cx.local.received.split();
        let (transmit_in, transmit_out) = cx.local.transmit.split();
        let mut link = Link {
            transmit: transmit_in,
            dropped: 0,
        };
        if !cfg!(feature = "standalone") {
            rx.listen();
            // Queued now, sent once `usart2` runs (after `init`).
            driver.start(&mut link);
        }

        // Control period / link watchdog timer, and the IWDG it feeds.
        let mut timer = dp.TIM5.counter_hz(&mut rcc);
        let rate = (1_000_000 / rig.period_us().max(1)).Hz();
        if timer.start(rate).is_err() {
            panic!("TIM5 period");
        }
        timer.listen(Event::Update);
        let mut watchdog = IndependentWatchdog::new(dp.IWDG);
        watchdog.start(WATCHDOG_MS.millis());

        defmt::info!(
            "twinrotor firmware: {} at {} us, link on USART2 at {} Bd",
            SELECTED_ID,
            rig.period_us(),
            BAUD
        );
        let board = Board {
            driver,
            received: received_out,
            link,
            timer,
            watchdog,
            logged: ArmState::Disarmed,
            #[cfg(feature = "standalone")]
            standalone: (
                dp.GPIOC.split(&mut rcc).pc13.into_pull_up_input(),
                crate::standalone::Standalone::new(rig.period_us()),
            ),
        };
        let uart = Uart {
            tx,
            rx,
            received: received_in,
            transmit: transmit_out,
            lost: false,
        };
        (Shared {}, Local { uart, board })
    }

    /// The link's bytes in and out; pends `control` when a frame has ended.
    #[task(binds = USART2, priority = 2, local = [uart])]
    fn usart2(cx: usart2::Context) {
        if cx.local.uart.serve() {
            rtic::pend(stm32f4xx_hal::pac::Interrupt::TIM5);
        }
    }

    /// The session: the frames `usart2` handed over, and the period on TIM5's update.
    #[task(binds = TIM5, priority = 1, local = [board])]
    fn control(cx: control::Context) {
        cx.local.board.serve();
    }
}
