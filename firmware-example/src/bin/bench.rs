//! Instructions per controller step on the emulated Cortex-M4F.
//!
//! Run under QEMU with `-icount shift=0` (one guest instruction per virtual ns): SysTick,
//! clocked from the 25 MHz core clock of `mps2-an386`, then counts exactly one tick per 40
//! instructions (`docs/toolchain.md` §Instruction counts). For each controller, [`STEPS`]
//! steps on varied inputs
//! are timed as one batch, minus the same loop without the step (input loads, `black_box`), and
//! each step is also timed alone for the maximum. These are instruction counts, not cycles.
//!
//! ```text
//! cargo build --release --target thumbv7em-none-eabihf --features qemu --bin bench
//! qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic -icount shift=0 \
//!     -semihosting-config enable=on,target=native -kernel target/thumbv7em-none-eabihf/release/bench
//! ```
#![no_std]
#![no_main]

use core::hint::black_box;

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::hprintln;
use twinrotor_core::{Controller, Measurement, Reference, math};
use twinrotor_firmware::controllers;
use twinrotor_firmware::qemu::exit;
use twinrotor_runtime::Exit;

#[path = "../fast_math.rs"]
mod fast_math;

/// Steps per batch.
const STEPS: usize = 1000;
/// Guest instructions per SysTick tick with `-icount shift=0` on mps2-an386.
const INSTRUCTIONS_PER_TICK: u32 = 40;

/// Budgets of the issue (instructions per step, both axes).
const FUZZY_BUDGET: u32 = 1_500;
const DILQR_BUDGET: u32 = 400;

type Inputs = [(Reference, Measurement); STEPS];

/// A small deterministic generator: inputs must vary, so that no branch is always taken.
struct Lcg(u32);

impl Lcg {
    /// Uniform in `[-a, a]`.
    fn next(&mut self, a: f32) -> f32 {
        self.0 = self.0.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let unit = (self.0 >> 8) as f32 / (1u32 << 24) as f32; // [0, 1)
        a * (2.0 * unit - 1.0)
    }
}

/// References and measurements within a rig's range: reference angles up to `angle` rad,
/// rates up to `rate` rad/s. The measured angles walk in steps of at most 0.04 rad per period
/// (within ±1.5 `angle`): slow enough for every controller's jump check to accept them, so
/// the bench times the real step, not the rejection path; tracking errors still span up to
/// 2.5 `angle`.
fn inputs(angle: f32, rate: f32, seed: u32) -> Inputs {
    let mut rng = Lcg(seed);
    let mut measured = [0.0f32; 2];
    core::array::from_fn(|_| {
        let reference = Reference {
            angle: [rng.next(angle), rng.next(angle)],
            rate: [rng.next(rate * 0.2), rng.next(rate * 0.2)],
        };
        for y in &mut measured {
            let next = *y + rng.next(0.04);
            // Reflect at the walk's bounds instead of leaving the range.
            *y = if next.abs() > 1.5 * angle { *y } else { next };
        }
        let measurement = Measurement {
            angle: measured,
            rate: [rng.next(rate), rng.next(rate)],
        };
        (reference, measurement)
    })
}

struct Clock(SYST);

impl Clock {
    fn start(mut syst: SYST) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(0x00FF_FFFF);
        syst.clear_current();
        syst.enable_counter();
        Self(syst)
    }

    fn now() -> u32 {
        SYST::get_current()
    }

    /// Ticks from `start` to `end` of the 24-bit down-counter (at most one wrap: batches are
    /// far shorter than 2²⁴ ticks).
    fn ticks(start: u32, end: u32) -> u32 {
        start.wrapping_sub(end) & 0x00FF_FFFF
    }
}

/// Mean instructions per step over the batch (loop overhead removed) and the largest single
/// step (±40, the tick), of `step` on `state`; `before_pass` runs (untimed) before each of the
/// two passes over the inputs, so that both time the same steps from the same state.
fn measure<T>(
    inputs: &Inputs,
    state: &mut T,
    mut before_pass: impl FnMut(&mut T),
    mut step: impl FnMut(&mut T, &Reference, &Measurement) -> [f32; 2],
) -> (u32, u32) {
    // Baseline: the same loop, the inputs loaded and "used", no step.
    let t0 = Clock::now();
    for (r, m) in inputs {
        black_box((black_box(r), black_box(m)));
    }
    before_pass(state);
    let t1 = Clock::now();
    for (r, m) in inputs {
        black_box(step(state, black_box(r), black_box(m)));
    }
    let t2 = Clock::now();
    let batch = Clock::ticks(t1, t2).saturating_sub(Clock::ticks(t0, t1));
    let mean = batch * INSTRUCTIONS_PER_TICK / STEPS as u32;

    let empty = {
        let a = Clock::now();
        let b = Clock::now();
        Clock::ticks(a, b)
    };
    before_pass(state);
    let mut max = 0;
    for (r, m) in inputs {
        let a = Clock::now();
        black_box(step(state, black_box(r), black_box(m)));
        let b = Clock::now();
        max = max.max(Clock::ticks(a, b).saturating_sub(empty));
    }
    (mean, max * INSTRUCTIONS_PER_TICK)
}

/// [`measure`] of a controller's step, reset before each pass (without it the second pass
/// would start with a jump from the first pass' last angle and time rejected steps).
fn measure_controller<C: Controller>(inputs: &Inputs, c: &mut C) -> (u32, u32) {
    measure(inputs, c, |c| c.reset(), |c, r, m| c.step(r, m).u)
}

/// [`measure`] of a function without state.
fn measure_fn(
    inputs: &Inputs,
    mut f: impl FnMut(&Reference, &Measurement) -> [f32; 2],
) -> (u32, u32) {
    measure(inputs, &mut (), |_| {}, |_, r, m| f(r, m))
}

fn report(name: &str, (mean, max): (u32, u32), budget: Option<u32>) {
    let verdict = match budget {
        Some(b) if mean <= b => " (budget ≤ ",
        Some(_) => " (OVER budget ≤ ",
        None => "",
    };
    match budget {
        Some(b) => hprintln!(
            "bench {:<8} {:>6} instructions/step mean, max {:>6}{}{})",
            name,
            mean,
            max,
            verdict,
            b
        ),
        None => hprintln!(
            "bench {:<8} {:>6} instructions/step mean, max {:>6}",
            name,
            mean,
            max
        ),
    }
}

#[entry]
fn main() -> ! {
    let Some(peripherals) = cortex_m::Peripherals::take() else {
        exit(Exit::Panic)
    };
    let _clock = Clock::start(peripherals.SYST);
    hprintln!(
        "instructions per step on the emulated Cortex-M4F (QEMU -icount shift=0, SysTick × {}), {} steps",
        INSTRUCTIONS_PER_TICK,
        STEPS
    );

    let trms = inputs(1.2, 3.0, 1);
    let tras = inputs(1.0, 2.0, 2);

    let Ok(mut fuzzy) = controllers::fuzzy() else {
        exit(Exit::Config)
    };
    report(
        "fuzzy",
        measure_controller(&trms, &mut fuzzy),
        Some(FUZZY_BUDGET),
    );
    let Ok(mut lqr) = controllers::lqr() else {
        exit(Exit::Config)
    };
    report("lqr", measure_controller(&trms, &mut lqr), None);
    let Ok(mut dilqr) = controllers::dilqr() else {
        exit(Exit::Config)
    };
    report(
        "dilqr",
        measure_controller(&tras, &mut dilqr),
        Some(DILQR_BUDGET),
    );
    let Ok(mut ccpid) = controllers::ccpid() else {
        exit(Exit::Config)
    };
    report("ccpid", measure_controller(&tras, &mut ccpid), None);

    // The stability guard of a parameter change (`params::Guard`, f64 in software on the
    // M4F): one `ParamTable::check` of a gain within its range, between two periods.
    {
        use twinrotor_firmware::config::{CCPID, CCPID_MODEL, LQR, LQR_MODEL};
        use twinrotor_runtime::params::{ccpid, lqr};
        let lqr_table = lqr::guarded_table(&LQR, LQR_MODEL, 0);
        report(
            "lqr guard",
            measure_fn(&trms, |r, _| {
                let k = LQR.k[0][0] * (1.0 + 0.5 * r.angle[0]);
                [
                    f32::from(u8::from(lqr_table.check(0, k, false).is_ok())),
                    0.0,
                ]
            }),
            None,
        );
        let ccpid_table = ccpid::guarded_table(&CCPID, CCPID_MODEL, 0);
        report(
            "ccpid guard",
            measure_fn(&tras, |r, _| {
                let kp = CCPID.own[0].kp * (1.0 + 0.5 * r.angle[0]);
                [
                    f32::from(u8::from(ccpid_table.check(0, kp, false).is_ok())),
                    0.0,
                ]
            }),
            None,
        );
    }

    // RAM of the control state (all of it lives on the stack of `main` in the firmware).
    type Session<C> =
        twinrotor_runtime::Session<twinrotor_runtime::LinkSensor, C, twinrotor_runtime::NoMotors>;
    hprintln!(
        "state bytes (controller / link session with it): fuzzy {} / {}, lqr {} / {}, dilqr {} / {}, ccpid {} / {}",
        size_of_val(&fuzzy),
        size_of::<Session<twinrotor_core::fuzzy::FuzzyController>>(),
        size_of_val(&lqr),
        size_of::<Session<twinrotor_core::lqr::LqrPid>>(),
        size_of_val(&dilqr),
        size_of::<Session<twinrotor_core::dilqr::Dilqr>>(),
        size_of_val(&ccpid),
        size_of::<Session<twinrotor_core::pid::CrossCoupledPid>>()
    );

    // The feed-forward's cosine, fast and libm, alone.
    report(
        "cos_fast",
        measure_fn(&trms, |r, _| [math::cos_fast(r.angle[0]), 0.0]),
        None,
    );
    report(
        "libm cos",
        measure_fn(&trms, |r, _| [math::cos(r.angle[0]), 0.0]),
        None,
    );

    // Fast math (docs/fixed-point.md §Fast math): instructions per call on the same angles,
    // and the largest error over ±RANGE.
    {
        use fast_math::*;
        use twinrotor_core::scalar::{Q12_20, Scalar};
        for (name, f) in F32_COSINES {
            let (mean, _) = measure_fn(&trms, |r, _| [f(r.angle[0]), 0.0]);
            hprintln!(
                "fast math f32 cos {:<10} {:>5} instructions/call, max error {} e-9",
                name,
                mean,
                nano(max_error_f32(f))
            );
        }
        for (name, f) in Q12_20_COSINES {
            let (mean, _) = measure_fn(&trms, |r, _| {
                [f(Q12_20::from_f32(r.angle[0])).to_f32(), 0.0]
            });
            let (convert, _) =
                measure_fn(&trms, |r, _| [Q12_20::from_f32(r.angle[0]).to_f32(), 0.0]);
            hprintln!(
                "fast math Q12.20 cos {:<7} {:>5} instructions/call ({} with the f32 conversions), max error {} e-9",
                name,
                mean.saturating_sub(convert),
                mean,
                nano(max_error_q12_20(f))
            );
        }
    }

    exit(Exit::Done)
}
