//! Instructions per controller step of ARMv6-M (Cortex-M0/M0+) code: fixed point vs soft-float.
//!
//! Built for `thumbv6m-none-eabi` (no FPU: every `f32` operation is a library call) and run on
//! QEMU's `mps2-an385` (a Cortex-M3, which executes ARMv6-M code unchanged: the same instruction
//! stream, so the same instruction count as on a Cortex-M0) with `-icount shift=0`: SysTick,
//! clocked from the 25 MHz core clock, counts one tick per 40 instructions, as in `bench`.
//! These are instruction counts, not cycles.
//!
//! ```text
//! cargo build --release --target thumbv6m-none-eabi --features qemu --bin bench_m0
//! qemu-system-arm -cpu cortex-m3 -machine mps2-an385 -nographic -icount shift=0 \
//!     -semihosting-config enable=on,target=native -kernel target/thumbv6m-none-eabi/release/bench_m0
//! ```
#![no_std]
#![no_main]

use core::hint::black_box;

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::hprintln;
use twinrotor_core::dilqr::Dilqr;
use twinrotor_core::fuzzy::{FuzzyController, FuzzySystem};
use twinrotor_core::lqr::LqrPid;
use twinrotor_core::pid::CrossCoupledPid;
use twinrotor_core::{Controller, Measurement, Reference};

#[path = "../fast_math.rs"]
mod fast_math;
use twinrotor_firmware::qemu::exit;
use twinrotor_runtime::Exit;

/// Steps per batch.
const STEPS: usize = 500;
/// Guest instructions per SysTick tick with `-icount shift=0` (25 MHz core clock).
const INSTRUCTIONS_PER_TICK: u32 = 40;

type Inputs = [(Reference, Measurement); STEPS];

/// The inputs of `bench` (the same generator and walk).
struct Lcg(u32);

impl Lcg {
    fn next(&mut self, a: f32) -> f32 {
        self.0 = self.0.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let unit = (self.0 >> 8) as f32 / (1u32 << 24) as f32;
        a * (2.0 * unit - 1.0)
    }
}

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
            *y = if next.abs() > 1.5 * angle { *y } else { next };
        }
        let measurement = Measurement {
            angle: measured,
            rate: [rng.next(rate), rng.next(rate)],
        };
        (reference, measurement)
    })
}

fn now() -> u32 {
    SYST::get_current()
}

fn ticks(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & 0x00FF_FFFF
}

/// Mean instructions per step over the batch, the same loop without the step subtracted.
fn measure(inputs: &Inputs, mut step: impl FnMut(&Reference, &Measurement) -> [f32; 2]) -> u32 {
    let t0 = now();
    for (r, m) in inputs {
        black_box((black_box(r), black_box(m)));
    }
    let t1 = now();
    for (r, m) in inputs {
        black_box(step(black_box(r), black_box(m)));
    }
    let t2 = now();
    ticks(t1, t2).saturating_sub(ticks(t0, t1)) * INSTRUCTIONS_PER_TICK / STEPS as u32
}

/// The figures docs/fixed-point.md quotes (§Cost on a Cortex-M0), instructions per step: a
/// measured step more than 5 % away from its figure fails the bench (code placement moves them
/// by a few instructions, a change of the code by more). Fuzzy, FF+LQR+PID, DILQRC, CCPIDC;
/// soft-float `f32` and fixed point.
const DOCUMENTED: [(&str, u32, u32); 4] = [
    ("fuzzy", 20_399, 2_614),
    ("lqr", 7_497, 1_620),
    ("dilqr", 10_160, 2_396),
    ("ccpid", 5_851, 1_672),
];

/// Print `got` against the documented figure of `name` and `arith`; `false` if more than 5 %
/// off.
fn within_documented(name: &str, fixed: bool, got: u32) -> bool {
    let Some(&(_, soft, fix)) = DOCUMENTED.iter().find(|(n, ..)| *n == name) else {
        return false;
    };
    let documented = if fixed { fix } else { soft };
    let ok = got.abs_diff(documented) * 20 <= documented;
    if !ok {
        hprintln!(
            "bench_m0 FAILED: {} {} {} instructions/step, docs/fixed-point.md says {} (±5 %)",
            name,
            if fixed { "fixed" } else { "soft-float" },
            got,
            documented
        );
    }
    ok
}

/// Time the FF+LQR+PID (on the TRMS inputs), DILQRC and CCPIDC (on the TRAS inputs) steps in
/// one number format, print them and check them against their figures; `false` if one is off.
fn state_space_steps(
    fixed: bool,
    (trms, tras): (&Inputs, &Inputs),
    (lqr, dilqr, ccpid): (
        &mut impl Controller,
        &mut impl Controller,
        &mut impl Controller,
    ),
) -> bool {
    let format = if fixed { "fixed     " } else { "soft-float" };
    let mut ok = true;
    for (name, got) in [
        ("lqr", measure(trms, step_of(lqr))),
        ("dilqr", measure(tras, step_of(dilqr))),
        ("ccpid", measure(tras, step_of(ccpid))),
    ] {
        hprintln!("bench_m0 {} {} {} instructions/step", name, format, got);
        ok &= within_documented(name, fixed, got);
    }
    ok
}

fn step_of<C: Controller>(c: &mut C) -> impl FnMut(&Reference, &Measurement) -> [f32; 2] + '_ {
    move |r, m| c.step(r, m).u
}

#[entry]
fn main() -> ! {
    let Some(mut peripherals) = cortex_m::Peripherals::take() else {
        exit(Exit::Panic)
    };
    let syst = &mut peripherals.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();

    let trms = inputs(1.2, 3.0, 1);
    // Taskin's controller with the rig file's settings (the firmware's constructors).
    let (Ok(mut float), Ok(mut fixed)) = (
        twinrotor_firmware::controllers::fuzzy(),
        twinrotor_firmware::controllers::fuzzy_fixed(),
    ) else {
        exit(Exit::Config)
    };
    let soft = measure(&trms, step_of(&mut float));
    let fixed = measure(&trms, step_of(&mut fixed));
    hprintln!("bench_m0 fuzzy soft-float {} instructions/step", soft);
    hprintln!("bench_m0 fuzzy fixed      {} instructions/step", fixed);
    let mut ok = within_documented("fuzzy", false, soft) & within_documented("fuzzy", true, fixed);
    // The state-space and PID controllers: the same code in soft-float `f32` and fixed point,
    // with the rig file's settings (the firmware's constructors). A constructor that fails is
    // a failed bench, not a skipped one.
    let tras = inputs(1.0, 2.0, 2);
    let (Ok(mut lqr), Ok(mut dilqr), Ok(mut ccpid)) = (
        twinrotor_firmware::controllers::lqr(),
        twinrotor_firmware::controllers::dilqr(),
        twinrotor_firmware::controllers::ccpid(),
    ) else {
        hprintln!("bench_m0 FAILED: a controller's configuration was rejected");
        exit(Exit::Config)
    };
    ok &= state_space_steps(false, (&trms, &tras), (&mut lqr, &mut dilqr, &mut ccpid));
    use twinrotor_firmware::config::{CCPID, DILQR, LQR, TRAS, TRMS};
    let (Ok(mut lqr), Ok(mut dilqr), Ok(mut ccpid)) = (
        LqrPid::new_fixed(TRMS.period_s, LQR),
        Dilqr::new_fixed(TRAS.period_s, DILQR),
        CrossCoupledPid::new_fixed(TRAS.period_s, CCPID),
    ) else {
        hprintln!("bench_m0 FAILED: a fixed-point controller's configuration was rejected");
        exit(Exit::Config)
    };
    ok &= state_space_steps(true, (&trms, &tras), (&mut lqr, &mut dilqr, &mut ccpid));
    hprintln!(
        "bench_m0 state bytes: lqr f32 {}, fixed {}; dilqr f32 {}, fixed {}; ccpid f32 {}, fixed {}",
        size_of::<LqrPid>(),
        size_of_val(&lqr),
        size_of::<Dilqr>(),
        size_of_val(&dilqr),
        size_of::<CrossCoupledPid>(),
        size_of_val(&ccpid)
    );
    // The controller around a system that costs nothing: input checks, scaling, saturation.
    #[derive(Clone, Copy)]
    struct Zero;
    impl FuzzySystem for Zero {
        type Format = twinrotor_core::fuzzy::Float;
        fn evaluate(&self, inputs: [f32; 3]) -> f32 {
            black_box(inputs)[0]
        }
    }
    let mut shell = FuzzyController::new(TRMS.period_s, Zero, twinrotor_firmware::config::FUZZY);
    hprintln!(
        "bench_m0 fuzzy shell {} instructions/step",
        measure(&trms, step_of(&mut shell))
    );
    // The fuzzy system alone (one axis' normalised inputs).
    let fis = |fixed: bool| {
        move |r: &Reference, m: &Measurement| {
            let x = [r.angle[0], m.rate[0] * 0.3, m.angle[0]];
            let u = if fixed {
                twinrotor_core::fuzzy::TaskinFixed.evaluate(x)
            } else {
                twinrotor_core::fuzzy::Taskin.evaluate(x)
            };
            [u, 0.0]
        }
    };
    hprintln!(
        "bench_m0 FIS soft-float {} instructions/evaluation",
        measure(&trms, fis(false))
    );
    hprintln!(
        "bench_m0 FIS fixed      {} instructions/evaluation",
        measure(&trms, fis(true))
    );
    // The feed-forward's cosine in soft-float, fast and libm.
    hprintln!(
        "bench_m0 cos_fast soft-float {} instructions",
        measure(&trms, |r, _| [
            twinrotor_core::math::cos_fast(r.angle[0]),
            0.0
        ])
    );
    hprintln!(
        "bench_m0 libm cos soft-float {} instructions",
        measure(&trms, |r, _| [twinrotor_core::math::cos(r.angle[0]), 0.0])
    );
    // The fixed-point feed-forward cosine (Q12.20 in and out, as in the fixed FF+LQR+PID),
    // the conversions from and to `f32` included.
    {
        use twinrotor_core::scalar::{Q12_20, Scalar};
        hprintln!(
            "bench_m0 cos Q12.20 {} instructions",
            measure(&trms, |r, _| [
                Q12_20::from_f32(r.angle[0]).cos_fast().to_f32(),
                0.0
            ])
        );
        let angles: [Q12_20; STEPS] = core::array::from_fn(|i| {
            let (r, _) = &trms[i];
            Q12_20::from_f32(r.angle[0])
        });
        let t0 = now();
        for x in &angles {
            black_box(black_box(x));
        }
        let t1 = now();
        for x in &angles {
            black_box(black_box(x).cos_fast());
        }
        let t2 = now();
        hprintln!(
            "bench_m0 cos Q12.20 alone {} instructions",
            ticks(t1, t2).saturating_sub(ticks(t0, t1)) * INSTRUCTIONS_PER_TICK / STEPS as u32
        );
    }
    // Fast math (docs/fixed-point.md §Fast math): instructions per call on the same angles,
    // and the largest error over ±RANGE.
    {
        use fast_math::*;
        use twinrotor_core::scalar::{Q12_20, Scalar};
        for (name, f) in F32_COSINES {
            hprintln!(
                "fast math f32 cos {:<10} {:>5} instructions/call, max error {} e-9",
                name,
                measure(&trms, |r, _| [f(r.angle[0]), 0.0]),
                nano(max_error_f32(f))
            );
        }
        for (name, f) in Q12_20_COSINES {
            let with = measure(&trms, |r, _| {
                [f(Q12_20::from_f32(r.angle[0])).to_f32(), 0.0]
            });
            let convert = measure(&trms, |r, _| [Q12_20::from_f32(r.angle[0]).to_f32(), 0.0]);
            hprintln!(
                "fast math Q12.20 cos {:<7} {:>5} instructions/call ({} with the f32 conversions), max error {} e-9",
                name,
                with.saturating_sub(convert),
                with,
                nano(max_error_q12_20(f))
            );
        }
    }
    // What the fixed-point DILQRC step is made of: one Q12.20 product, one sum, and the
    // conversions of an input and a command.
    // (docs/fixed-point.md §Cost on an FPU-less core)
    {
        use twinrotor_core::scalar::{Q12_20, Scalar};
        let values: [(Q12_20, Q12_20); STEPS] = core::array::from_fn(|i| {
            let (r, m) = &trms[i];
            (Q12_20::from_f32(r.angle[0]), Q12_20::from_f32(m.angle[1]))
        });
        let per_op = |op: &dyn Fn(Q12_20, Q12_20) -> Q12_20| {
            let t0 = now();
            for (a, b) in &values {
                black_box((black_box(*a), black_box(*b)));
            }
            let t1 = now();
            for (a, b) in &values {
                black_box(op(black_box(*a), black_box(*b)));
            }
            let t2 = now();
            ticks(t1, t2).saturating_sub(ticks(t0, t1)) * INSTRUCTIONS_PER_TICK / STEPS as u32
        };
        hprintln!(
            "bench_m0 Q12.20 product {} instructions, sum {} instructions (call included)",
            per_op(&|a, b| a * b),
            per_op(&|a, b| a + b)
        );
        hprintln!(
            "bench_m0 f32 -> Q12.20 -> f32 {} instructions",
            measure(&trms, |r, _| [Q12_20::from_f32(r.angle[0]).to_f32(), 0.0])
        );
    }
    hprintln!(
        "bench_m0 state bytes: fuzzy f32 {}, fuzzy fixed {}",
        size_of::<FuzzyController>(),
        size_of::<FuzzyController<twinrotor_core::fuzzy::TaskinFixed>>()
    );
    if !ok {
        // A figure moved: the docs no longer say what the code costs.
        exit(Exit::Check)
    }
    exit(Exit::Done)
}
