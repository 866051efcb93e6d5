//! Board `stm32f4`: NUCLEO-F401RE (STM32F401RET6, 84 MHz from the HSI, 512 KiB flash, 96 KiB
//! RAM), with stm32f4xx-hal 0.23.
//!
//! | function                    | peripheral       | pins (Arduino header)                 |
//! |-----------------------------|------------------|---------------------------------------|
//! | motor PWM, 20 kHz           | TIM2 CH1 / CH2   | PA0 (A0) first motor, PA1 (A1) second |
//! | motor direction             | GPIO push-pull   | PA8 (D7) first, PB10 (D6) second      |
//! | encoder, first axis         | TIM3 encoder     | PA6 (D12) / PA7 (D11)                 |
//! | encoder, second axis        | TIM4 encoder     | PB6 (D10) / PB7 (morpho CN7-21)       |
//! | control-loop / session IRQ  | TIM5 update      | —                                     |
//! | hardware watchdog (50 ms)   | IWDG, fed by TIM5 | —                                    |
//! | link to the host, 921 600 Bd| USART2 IRQ       | PA2 / PA3 (ST-LINK virtual COM port)  |
//! | log                         | defmt over RTT   | SWD (probe-rs)                        |
//!
//! Interrupts: USART2 (priority 0, the highest) only moves bytes between the USART and two
//! queues ([`Uart`]); TIM5 (priority 1) runs the session: it decodes the received bytes,
//! answers frames, and on its timer's update runs the period (the control tick, the link
//! watchdog). USART2 pends TIM5 when a frame ends, so frames are answered at once, not at the
//! next period. The session never masks interrupts while it computes: USART2 preempts a tick,
//! and the only critical sections are the queue hand-overs (a few queue operations, at most
//! [`TX_CHUNK`] bytes: well under the 10.9 µs of one byte at 921 600 Bd), so the F401's USART,
//! which holds one received byte and has no FIFO, is read before the next byte completes.
//!
//! Two builds:
//! - **rig** (default): TIM5 runs the control loop at the controller's period on the encoders
//!   and the motors; the host (`twinrotor-sim board`) streams `Measurement` frames whose
//!   reference the loop follows (their counts are ignored); the first tick on each measurement
//!   answers it with its `Command` (command, flags, the measured angles): the telemetry.
//! - **`hil`**: the host plant's counts replace the encoders; each `Measurement` runs one tick
//!   as soon as it is received (lockstep, like QEMU) and is answered with its `Command`; the
//!   motor outputs are driven all the same. TIM5's period is the link watchdog.
//!
//! Safe state: the board starts **disarmed** (motors off, commands zero, no latched fault) and
//! drives the motors only after the host's `Arm` (matching handshake, enough valid readings;
//! `twinrotor_runtime::arming`). While armed, more than `link_loss_periods` periods without a
//! measurement (counted by TIM5), or a latched control-loop fault (an implausible encoder
//! reading, ...), is a failsafe: motors off at once, every command flagged `FAILSAFE`, a defmt
//! error logged, until the host sends `Disarm` and `Arm` again. Until the host's first frame the
//! board repeats its `Hello` every [`HELLO_REPEAT_TICKS`] periods. `Stop` from the host, or too
//! many bad frames, stops the motors and resets the MCU (a new session with `Hello`). The
//! H-bridge inputs need pull-downs so that they stay off during reset.

use core::cell::RefCell;

use cortex_m::interrupt::Mutex;
use defmt_rtt as _;
use heapless::Deque;
use panic_probe as _;
use stm32f4xx_hal::gpio::{Output, PA8, PB10, PushPull};
use stm32f4xx_hal::pac::{self, TIM2, TIM5, USART2, interrupt};
#[cfg(not(feature = "hil"))]
use stm32f4xx_hal::pac::{TIM3, TIM4};
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::qei::Qei;
use stm32f4xx_hal::rcc::Config;
use stm32f4xx_hal::serial::{Rx, Tx, TxISR, TxListen};
use stm32f4xx_hal::timer::{CounterHz, Event, PwmChannel};
use stm32f4xx_hal::watchdog::IndependentWatchdog;
use twinrotor_core::Reference;
use twinrotor_core::hw::{CommandLimit, HBridge, HBridgePair, QuadratureCounter};
use twinrotor_link::{ArmState, FrameDecoder, LinkError, Message};

use crate::config::Rig;
use crate::controllers::{SELECTED_ID, SELECTED_RIG, Selected, selected, selected_checksum};
#[cfg(feature = "hil")]
use twinrotor_runtime::LatchCounts;
#[cfg(feature = "hil")]
use twinrotor_runtime::LinkSensor;
use twinrotor_runtime::{ArmingConfig, Exit, Received, Session, Sink, send};

/// Independent watchdog timeout, ms: five of the slowest rig's 10 ms periods without a TIM5
/// tick reset the MCU.
const WATCHDOG_MS: u32 = 50;

/// Periods between two `Hello`s until the host's first frame (at 1 ms: 0.1 s).
pub const HELLO_REPEAT_TICKS: u32 = 100;

/// The link baud rate (`twinrotor-sim hil --baud`'s default).
pub const BAUD: u32 = 921_600;

/// PWM frequency of the motor drives, Hz (above hearing, within H-bridge switching limits).
const PWM_HZ: u32 = 20_000;

/// A 16-bit timer in encoder mode (auto-reload 0xFFFF, as `QuadratureCounter` requires).
pub struct TimerEncoder<TIM: stm32f4xx_hal::qei::Instance>(Qei<TIM>);

impl<TIM> QuadratureCounter for TimerEncoder<TIM>
where
    TIM: stm32f4xx_hal::qei::Instance<Width = u16>,
{
    type Error = core::convert::Infallible;

    fn count(&mut self) -> Result<u16, Self::Error> {
        Ok(self.0.count())
    }
}

type Motors = HBridgePair<
    PwmChannel<TIM2, 0>,
    PA8<Output<PushPull>>,
    PwmChannel<TIM2, 1>,
    PB10<Output<PushPull>>,
>;

#[cfg(not(feature = "hil"))]
type Sensor = twinrotor_core::hw::EncoderPair<TimerEncoder<TIM3>, TimerEncoder<TIM4>>;
#[cfg(feature = "hil")]
type Sensor = LinkSensor;

/// USART2 and the byte queues between its interrupt and the session: all that the USART2
/// handler touches, in critical sections of a few queue operations.
///
/// Sending never waits: frames go into `transmit`, which the USART2 interrupt drains one byte
/// per TXE (transmit register empty) event. A frame that does not fit the queue is dropped
/// whole (the host then times out on it rather than receiving half of it).
struct Uart {
    tx: Tx<USART2>,
    rx: Rx<USART2>,
    /// Bytes to send.
    transmit: Deque<u8, TX_QUEUE_LEN>,
    /// Bytes received, for the session; `None` where bytes were lost (an overrun, framing or
    /// noise error, or a full queue).
    received: Deque<Option<u8>, RX_QUEUE_LEN>,
    /// Frames dropped because the transmit queue was full.
    dropped: u32,
}

/// Bytes the transmit queue holds: several of the longest frames.
const TX_QUEUE_LEN: usize = 4 * twinrotor_link::MAX_FRAME_LEN;

/// Bytes the receive queue holds: several of the longest frames (the session empties it on
/// every frame end and every period).
const RX_QUEUE_LEN: usize = 4 * twinrotor_link::MAX_FRAME_LEN;

/// Bytes queued for sending per critical section: a few hundred cycles at most, a fraction of
/// a byte time at [`BAUD`].
pub const TX_CHUNK: usize = 8;

static UART: Mutex<RefCell<Option<Uart>>> = Mutex::new(RefCell::new(None));

/// `f` on the UART in a critical section (`None` before it is set up).
fn with_uart<R>(f: impl FnOnce(&mut Uart) -> R) -> Option<R> {
    cortex_m::interrupt::free(|cs| UART.borrow(cs).borrow_mut().as_mut().map(f))
}

impl Uart {
    /// Move queued bytes into the USART while it can take them; stop the TXE interrupt once
    /// the queue is empty.
    fn drain(&mut self) {
        while self.tx.is_tx_empty() {
            let Some(byte) = self.transmit.pop_front() else {
                self.tx.unlisten();
                return;
            };
            let _ = self.tx.write(byte);
        }
    }

    /// Move the received bytes into `received`; whether a frame ended (a delimiter, zero) or
    /// bytes were lost, i.e. whether the session has work.
    fn receive(&mut self) -> bool {
        let mut wake = false;
        loop {
            let item = match self.rx.read() {
                Ok(byte) => Some(byte),
                Err(stm32f4xx_hal::nb::Error::WouldBlock) => break,
                // Overrun, framing or noise error: bytes were lost, so was (part of) a frame.
                Err(stm32f4xx_hal::nb::Error::Other(_)) => None,
            };
            wake |= item.is_none_or(|byte| byte == 0);
            if self.received.push_back(item).is_err() {
                // Full: the last entry now stands for the bytes lost.
                if let Some(last) = self.received.back_mut() {
                    *last = None;
                }
                wake = true;
            }
        }
        wake
    }
}

/// The session's byte sink: [`TX_CHUNK`] bytes per critical section into the UART's transmit
/// queue. Only the session (TIM5) adds to the queue and the USART2 interrupt only takes from
/// it, so room checked once stays.
struct Link;

impl Sink for Link {
    fn write_all(&mut self, bytes: &[u8]) {
        let fits = with_uart(|u| {
            let fits = u.transmit.capacity() - u.transmit.len() >= bytes.len();
            if !fits {
                u.dropped = u.dropped.saturating_add(1);
            }
            fits
        });
        if fits != Some(true) {
            return;
        }
        for chunk in bytes.chunks(TX_CHUNK) {
            with_uart(|u| {
                for &byte in chunk {
                    let _ = u.transmit.push_back(byte);
                }
                u.drain();
                if !u.transmit.is_empty() {
                    u.tx.listen();
                }
            });
        }
    }
}

/// The session's state: owned by the TIM5 handler once it runs (handed over in [`BOARD`]).
struct Board {
    session: Session<Sensor, Selected, Motors>,
    link: Link,
    decoder: FrameDecoder,
    tick_timer: CounterHz<TIM5>,
    /// Fed by every TIM5 period: if the loop interrupt stops running (a hang, an interrupt
    /// storm), it resets the MCU, which restarts disarmed with the motors off.
    watchdog: IndependentWatchdog,
    /// Periods since the last valid measurement.
    ticks_since_measurement: u32,
    /// The latest measurement's sequence number and reference.
    latest: Option<(u32, Reference)>,
    /// `latest` has not been answered yet (rig: the next tick answers it).
    fresh: bool,
    /// The host has sent a frame (no more `Hello` repeats).
    answered: bool,
    /// The arming state last logged.
    logged_state: ArmState,
    /// Standalone mode: the user button, its debouncer and the profile's clock.
    #[cfg(feature = "standalone")]
    standalone: Standalone,
}

/// The standalone mode's state (see `crate::standalone`).
#[cfg(feature = "standalone")]
struct Standalone {
    /// B1, PC13: low while pressed.
    pin: stm32f4xx_hal::gpio::PC13<stm32f4xx_hal::gpio::Input>,
    button: crate::standalone::Button,
    /// Ticks since arming (the profile's clock).
    ticks: u32,
    /// Ticks since boot, for the log rate.
    uptime: u32,
}

/// Standalone mode: log every this many ms.
#[cfg(feature = "standalone")]
const LOG_EVERY_MS: u32 = 100;
/// Standalone mode: the button must hold its level this long, ms.
#[cfg(feature = "standalone")]
const DEBOUNCE_MS: u32 = 20;

/// The session's state from `run` to the TIM5 handler's first call, which takes it: a
/// reference, so that the state itself is stored once (in `run`'s `singleton!`).
static BOARD: Mutex<RefCell<Option<&'static mut Board>>> = Mutex::new(RefCell::new(None));

impl Board {
    /// One control tick on the latest reference. The command goes back to the host if this
    /// tick is the first on that measurement: one `Command` per `Measurement`, as in lockstep,
    /// so the host's arming and `Arm`/`Status` exchange are the same as for `hil`; a tick
    /// without a new measurement (the host late by a period) follows the previous reference
    /// and sends nothing.
    #[cfg(not(feature = "standalone"))]
    fn tick(&mut self) {
        let (seq, reference) = self.latest.unwrap_or((0, Reference::default()));
        let reply = self.session.tick(seq, &reference);
        self.log_state();
        if core::mem::replace(&mut self.fresh, false) {
            send(&mut self.link, &reply);
        }
    }

    /// Standalone mode: one tick on the profile's reference; the button arms and disarms.
    #[cfg(feature = "standalone")]
    fn standalone_tick(&mut self) {
        use crate::config::PROFILE;
        let period_us = SELECTED_RIG.period_us.max(1);
        if self.standalone.button.sample(self.standalone.pin.is_low()) {
            let request = match self.session.arming().state() {
                ArmState::Disarmed => twinrotor_runtime::Handshake::new(
                    SELECTED_ID,
                    SELECTED_RIG.period_us,
                    selected_checksum(),
                )
                .arm_request(),
                ArmState::Armed | ArmState::Failsafe => Message::Disarm,
            };
            if let Received::Reply(Message::Status { state, reason, .. }) =
                self.session.receive(Ok(request))
            {
                defmt::info!("button: {} ({})", state, reason.as_str());
            }
            self.standalone.ticks = 0;
        }
        let armed = self.session.arming().state() == ArmState::Armed;
        let t_s = self.standalone.ticks as f32 * SELECTED_RIG.period_s;
        if armed && PROFILE.is_done(t_s) {
            let _ = self.session.receive(Ok(Message::Disarm));
            defmt::info!("profile done after {} s: disarmed", t_s);
        }
        let reference = Reference {
            angle: PROFILE.angle_at(t_s),
            rate: [0.0; 2],
        };
        let reply = self.session.tick(self.standalone.ticks, &reference);
        if armed {
            self.standalone.ticks = self.standalone.ticks.saturating_add(1);
        }
        self.standalone.uptime = self.standalone.uptime.wrapping_add(1);
        let log_every = (LOG_EVERY_MS * 1_000 / period_us).max(1);
        if self.standalone.uptime.is_multiple_of(log_every)
            && let Message::Command {
                u, faults, angle, ..
            } = reply
        {
            defmt::info!(
                "t {=f32} s ref {} angle {} u {} state {} faults {=u8:#04x}",
                t_s,
                reference.angle,
                angle,
                u,
                self.session.arming().state(),
                faults.bits()
            );
        }
        self.log_state();
    }

    /// Log each change of the arming state once (with the failsafe's cause).
    fn log_state(&mut self) {
        let arming = self.session.arming();
        if arming.state() == self.logged_state {
            return;
        }
        self.logged_state = arming.state();
        match arming.state() {
            ArmState::Failsafe => defmt::error!(
                "failsafe (motors off): {}; loop fault {}",
                arming.reason().as_str(),
                self.session.control().fault()
            ),
            state => defmt::info!("arming state {}", state),
        }
    }

    /// End the session: motors off, `Stop` if due (sent out before the reset), then reset the
    /// MCU.
    fn end(&mut self, exit: Exit) -> ! {
        let _ = self.session.stop_motors();
        if let Some(reason) = exit.stop_reason() {
            send(&mut self.link, &Message::Stop { reason });
            // Send it out before the reset (a few frames at most; USART2 drains it too).
            while with_uart(|u| {
                u.drain();
                !u.transmit.is_empty()
            }) == Some(true)
            {}
        }
        defmt::info!("session ended: {}", exit);
        cortex_m::peripheral::SCB::sys_reset()
    }

    fn on_frame(&mut self, frame: Result<Message, LinkError>) {
        match self.session.receive(frame) {
            Received::Measurement {
                seq,
                counts,
                reference,
            } => {
                self.answered = true;
                self.ticks_since_measurement = 0;
                self.latest = Some((seq, reference));
                self.fresh = true;
                #[cfg(feature = "hil")]
                {
                    self.session.sensor_mut().latch(counts);
                    self.tick();
                }
                #[cfg(not(feature = "hil"))]
                let _ = counts; // the rig's own encoders are the sensor
            }
            Received::Reply(reply) => {
                self.answered = true;
                self.log_state();
                send(&mut self.link, &reply);
            }
            Received::Exit(exit) => self.end(exit),
            Received::Nothing => {}
        }
    }
}

impl Board {
    /// One run of the session: the frames received so far, then the period if the timer's
    /// update is due (a run that USART2 pended for a frame has none).
    fn serve(&mut self) {
        while let Some(item) = with_uart(|u| u.received.pop_front()).flatten() {
            match item {
                Some(byte) => {
                    if let Some(frame) = self.decoder.push(byte) {
                        self.on_frame(frame);
                    }
                }
                None => self.on_frame(Err(LinkError::Truncated)),
            }
        }
        if self.tick_timer.wait().is_ok() {
            self.period();
        }
    }

    /// The period: the watchdogs, `Hello` repeats and (rig, standalone) the control tick.
    fn period(&mut self) {
        self.watchdog.feed();
        self.ticks_since_measurement = self.ticks_since_measurement.saturating_add(1);
        // The rig's readings come from its encoders, not from the link: while it is not
        // armed, a late measurement does not reset its count of valid readings (a USB serial
        // round trip is about one 1 ms period, so arming would never get its readings in a
        // row). While armed, and always in HIL, each whole period without one counts.
        // Standalone: no link, nothing to lose.
        let counts_loss = !cfg!(feature = "standalone")
            && (cfg!(feature = "hil") || self.session.arming().motors_enabled());
        if self.ticks_since_measurement > 1 && counts_loss {
            // A whole period without a measurement (link loss past the limit: failsafe).
            self.session.periods_lost(1);
            self.log_state();
        }
        if !self.answered
            && self
                .ticks_since_measurement
                .is_multiple_of(HELLO_REPEAT_TICKS)
        {
            let hello = self.session.hello();
            send(&mut self.link, &hello);
        }
        #[cfg(not(any(feature = "hil", feature = "standalone")))]
        self.tick();
        #[cfg(feature = "standalone")]
        self.standalone_tick();
    }
}

/// The session: the loop period (rig, standalone) or link watchdog (HIL) on the timer's
/// update, and the frames USART2 hands over. Interrupts stay enabled: USART2 preempts it.
#[interrupt]
fn TIM5() {
    static mut SESSION: Option<&'static mut Board> = None;
    if SESSION.is_none() {
        *SESSION = cortex_m::interrupt::free(|cs| BOARD.borrow(cs).take());
    }
    if let Some(board) = SESSION.as_mut() {
        board.serve();
    }
}

/// The link's bytes in and out; pends the session (TIM5) when a frame has ended.
#[interrupt]
fn USART2() {
    let wake = with_uart(|u| {
        let wake = u.receive();
        u.drain();
        wake
    });
    if wake == Some(true) {
        cortex_m::peripheral::NVIC::pend(pac::Interrupt::TIM5);
    }
}

fn limit(value: f32) -> CommandLimit {
    CommandLimit::new(value).unwrap_or(CommandLimit::NORMALISED)
}

/// Bring the board up and hand over to the interrupts.
pub fn run() -> ! {
    let rig: &Rig = &SELECTED_RIG;
    let Some(dp) = pac::Peripherals::take() else {
        panic!("peripherals taken twice")
    };
    let Some(mut core_peripherals) = cortex_m::Peripherals::take() else {
        panic!("core peripherals taken twice")
    };
    let mut rcc = dp.RCC.freeze(Config::hsi().sysclk(84.MHz()));
    let gpioa = dp.GPIOA.split(&mut rcc);
    let gpiob = dp.GPIOB.split(&mut rcc);

    // Motors: PWM magnitude + direction pin, sign-magnitude H-bridges.
    let (_pwm, (ch1, ch2, ..)) = dp.TIM2.pwm_hz(PWM_HZ.Hz(), &mut rcc);
    let mut pwm1 = ch1.with(gpioa.pa0);
    let mut pwm2 = ch2.with(gpioa.pa1);
    pwm1.enable();
    pwm2.enable();
    let [l0, l1] = rig.limits;
    let forward = stm32f4xx_hal::hal::digital::PinState::High;
    let motors = HBridgePair {
        first: HBridge::new(pwm1, gpioa.pa8.into_push_pull_output(), limit(l0), forward),
        second: HBridge::new(pwm2, gpiob.pb10.into_push_pull_output(), limit(l1), forward),
    };

    // Angles: the rig's encoders, or the host's counts (HIL).
    #[cfg(not(feature = "hil"))]
    let inner = {
        let first = TimerEncoder(Qei::new(dp.TIM3, (gpioa.pa6, gpioa.pa7), &mut rcc));
        let second = TimerEncoder(Qei::new(dp.TIM4, (gpiob.pb6, gpiob.pb7), &mut rcc));
        rig.encoders(first, second)
    };
    #[cfg(feature = "hil")]
    let inner = LinkSensor::new(rig);
    let Some(inner) = inner else {
        panic!("invalid rate filter constants")
    };
    let sensor = inner;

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
        selected_checksum(),
        ArmingConfig::DEFAULT,
    );

    // Link.
    let serial = match dp
        .USART2
        .serial::<u8>((gpioa.pa2, gpioa.pa3), BAUD.bps(), &mut rcc)
    {
        Ok(serial) => serial,
        Err(_) => panic!("USART2 configuration"),
    };
    let (tx, mut rx) = serial.split();
    // Standalone: no host, the link stays silent.
    let host = !cfg!(feature = "standalone");
    if host {
        rx.listen();
    }
    cortex_m::interrupt::free(|cs| {
        UART.borrow(cs).replace(Some(Uart {
            tx,
            rx,
            transmit: Deque::new(),
            received: Deque::new(),
            dropped: 0,
        }))
    });
    let mut link = Link;
    if host {
        send(&mut link, &session.hello());
    }

    // Loop / watchdog timer at the control period.
    let mut tick_timer = dp.TIM5.counter_hz(&mut rcc);
    let rate = (1_000_000 / rig.period_us.max(1)).Hz();
    if tick_timer.start(rate).is_err() {
        panic!("TIM5 period");
    }
    tick_timer.listen(Event::Update);
    let mut watchdog = IndependentWatchdog::new(dp.IWDG);
    watchdog.start(WATCHDOG_MS.millis());

    let board = Board {
        session,
        link,
        decoder: FrameDecoder::new(),
        tick_timer,
        watchdog,
        ticks_since_measurement: 0,
        latest: None,
        fresh: false,
        answered: cfg!(feature = "standalone"),
        logged_state: ArmState::Disarmed,
        #[cfg(feature = "standalone")]
        standalone: Standalone {
            pin: dp.GPIOC.split(&mut rcc).pc13.into_pull_up_input(),
            button: crate::standalone::Button::new(
                (DEBOUNCE_MS * 1_000 / rig.period_us.max(1)).clamp(1, u32::from(u16::MAX)) as u16,
            ),
            ticks: 0,
            uptime: 0,
        },
    };
    let Some(board) = cortex_m::singleton!(: Board = board) else {
        panic!("board set up twice")
    };
    cortex_m::interrupt::free(|cs| BOARD.borrow(cs).replace(Some(board)));
    defmt::info!(
        "twinrotor firmware: {} at {} us, link on USART2 at {} Bd",
        SELECTED_ID,
        rig.period_us,
        BAUD
    );
    // USART2 above TIM5 (lower number, higher priority; the F401 uses the upper 4 bits): a
    // byte is read while the session computes.
    // SAFETY: the handlers only touch `BOARD` and `UART`, both initialised above; changing
    // priorities before unmasking breaks no critical section (none relies on priorities).
    unsafe {
        core_peripherals
            .NVIC
            .set_priority(pac::Interrupt::USART2, 0x00);
        core_peripherals
            .NVIC
            .set_priority(pac::Interrupt::TIM5, 0x10);
        #[cfg(not(feature = "standalone"))]
        cortex_m::peripheral::NVIC::unmask(pac::Interrupt::USART2);
        cortex_m::peripheral::NVIC::unmask(pac::Interrupt::TIM5);
    }
    loop {
        cortex_m::asm::wfi();
    }
}
