//! Every controller recovers from bad samples: the recovery table.
//!
//! Each controller runs on its plant (fuzzy and FF+LQR+PID on the TRMS, DILQRC and CCPIDC on
//! the TRAS; the models of `twinrotor-plant`, the controllers of `twinrotor-core` at their paper
//! or default gains, driven directly as on target) until the loop has settled at the paper's
//! step (TRMS 1 rad on both axes, TRAS 0.8 / 0.3 rad). Then one input, on one axis, is replaced
//! by a bad value — in the measured angle, the measured rate, the reference angle or the
//! reference rate — for a single sample, or for a burst of [`BURST`] consecutive samples. Bad
//! values: NaN, ±∞, ±1e30, 1e3 (rad or rad/s) and a subnormal (1e-40: finite and inside every
//! range; in a measured angle it is a jump to ~0 that the controllers' jump check rejects, in a
//! reference it is a legitimate move of the reference to ~0 and back).
//!
//! Requirement (asserted for every cell): measured from the end of the injection, the
//! response of both axes is back inside the 5 % band around the step (5 % of each axis' step
//! size) within [`SINGLE_LIMIT_S`] after a single sample and [`BURST_LIMIT_S`] after a burst,
//! and stays inside to the end of the observation window ([`STAY_S`] more). After a burst of
//! the subnormal in a reference angle (a legitimate 10 s reference move to ~0) nothing is
//! rejected, so that cell is the controller's own response to a reference step of one axis
//! from a loop settled at the other reference: it measures the decoupling of the tuning.
//!
//! A rejected reference value (every bad value but the subnormal) with a good measurement
//! leaves the loop closed on the last plausible reference, so the response never leaves the
//! band: those cells are asserted to be 0 s ([`reference_held`]).
//!
//! The table (worst time back in band over the two axes, per class × input × controller) is
//! printed (`--nocapture`) and written to `target/recovery-table.md`.

use std::fmt::Write as _;

use twinrotor_core::dilqr::Dilqr;
use twinrotor_core::fuzzy::FuzzyController;
use twinrotor_core::lqr::{LqrPid, LqrPidConfig};
use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig};
use twinrotor_core::{Controller, Measurement, Quantity, Reference};
use twinrotor_plant::{Plant, Tras, Trms, step_zoh};
use twinrotor_sim::controllers::dilqr_paper_config;

/// Samples in a burst.
const BURST: usize = 1000;
/// Time allowed to get back in band after a single bad sample, s.
const SINGLE_LIMIT_S: f64 = 5.0;
/// Time allowed to get back in band after a burst, s.
const BURST_LIMIT_S: f64 = 10.0;
/// How long the response must then stay in band (observed), s.
const STAY_S: f64 = 5.0;
/// Settling time before the injection, s (the slowest, FF+LQR+PID, settles in 8.4 s).
const SETTLE_S: f64 = 20.0;

/// Whether `class` in `quantity` is a rejected reference value: the controller keeps the loop
/// closed on the last plausible reference, so the response must not leave the band at all.
fn reference_held(class: &str, quantity: Quantity) -> bool {
    let reference = matches!(quantity, Quantity::ReferenceAngle | Quantity::ReferenceRate);
    reference && !class.starts_with("subnormal")
}

/// The bad values, with their names in the table.
const CLASSES: [(&str, f32); 7] = [
    ("NaN", f32::NAN),
    ("+inf", f32::INFINITY),
    ("-inf", f32::NEG_INFINITY),
    ("+1e30", 1e30),
    ("-1e30", -1e30),
    ("1e3", 1e3),
    ("subnormal 1e-40", 1e-40),
];

/// One of the four controllers, concrete so that a settled loop can be cloned per injection.
#[derive(Clone)]
enum Any {
    Fuzzy(FuzzyController),
    Lqr(LqrPid),
    Dilqr(Box<Dilqr>),
    Ccpid(CrossCoupledPid),
}

impl Any {
    fn controller(&mut self) -> &mut dyn Controller {
        match self {
            Self::Fuzzy(c) => c,
            Self::Lqr(c) => c,
            Self::Dilqr(c) => c.as_mut(),
            Self::Ccpid(c) => c,
        }
    }
}

/// Where the bad value goes.
#[derive(Clone, Copy)]
struct Slot {
    quantity: Quantity,
    axis: usize,
}

/// A loop of one controller on its plant, at a constant step reference.
#[derive(Clone)]
struct Loop<P: Plant<N>, const N: usize> {
    plant: P,
    x: [f64; N],
    controller: Any,
    reference: [f32; 2],
    dt: f64,
}

impl<P: Plant<N> + Clone, const N: usize> Loop<P, N> {
    /// One period; `bad` replaces one input.
    fn tick(&mut self, bad: Option<(Slot, f32)>) {
        let angle = self.plant.angles(&self.x).map(|v| v as f32);
        let rate = self.plant.rates(&self.x).map(|v| v as f32);
        let mut m = Measurement { angle, rate };
        let mut r = Reference {
            angle: self.reference,
            rate: [0.0; 2],
        };
        if let Some((slot, value)) = bad {
            let target = match slot.quantity {
                Quantity::Angle => &mut m.angle,
                Quantity::Rate => &mut m.rate,
                Quantity::ReferenceAngle => &mut r.angle,
                Quantity::ReferenceRate => &mut r.rate,
            };
            target[slot.axis] = value;
        }
        let u = self.controller.controller().step(&r, &m).u.map(f64::from);
        self.x = step_zoh(&self.plant, &self.x, &u, &[0.0; 2], self.dt, 1);
    }

    /// Whether both axes are inside the 5 % band.
    fn in_band(&self) -> bool {
        let y = self.plant.angles(&self.x);
        y.iter()
            .zip(self.reference)
            .all(|(y, r)| (y - f64::from(r)).abs() <= 0.05 * f64::from(r.abs()))
    }

    fn ticks(&self, seconds: f64) -> usize {
        (seconds / self.dt).round() as usize
    }

    /// Inject `value` into `slot` for `samples` periods, then run `limit + STAY_S`; the time
    /// from the end of the injection to the last period out of band (`None` if still out at
    /// the end of the window).
    fn recovery(&self, slot: Slot, value: f32, samples: usize, limit: f64) -> Option<f64> {
        let mut lp = self.clone();
        for _ in 0..samples {
            lp.tick(Some((slot, value)));
        }
        let window = lp.ticks(limit + STAY_S);
        let mut last_out = None;
        for k in 0..window {
            if !lp.in_band() {
                last_out = Some(k);
            }
            lp.tick(None);
        }
        if !lp.in_band() {
            return None;
        }
        Some(last_out.map_or(0.0, |k| (k + 1) as f64 * lp.dt))
    }
}

/// The worst recovery time over both axes of `quantity`, for one controller and one class.
type Cell = Option<f64>;

struct Column {
    name: &'static str,
    /// `[class][quantity]` for single samples and bursts.
    single: [[Cell; 4]; 7],
    burst: [[Cell; 4]; 7],
}

fn worst(a: Cell, b: Cell) -> Cell {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        _ => None,
    }
}

fn column<P: Plant<N> + Clone, const N: usize>(name: &'static str, mut lp: Loop<P, N>) -> Column {
    for _ in 0..lp.ticks(SETTLE_S) {
        lp.tick(None);
    }
    assert!(lp.in_band(), "{name}: not settled before the injection");
    let mut single = [[Some(0.0); 4]; 7];
    let mut burst = [[Some(0.0); 4]; 7];
    for (c, (_, value)) in CLASSES.iter().enumerate() {
        for (q, quantity) in Quantity::ALL.into_iter().enumerate() {
            for axis in 0..2 {
                let slot = Slot { quantity, axis };
                single[c][q] = worst(single[c][q], lp.recovery(slot, *value, 1, SINGLE_LIMIT_S));
                burst[c][q] = worst(burst[c][q], lp.recovery(slot, *value, BURST, BURST_LIMIT_S));
            }
        }
    }
    Column {
        name,
        single,
        burst,
    }
}

fn render(columns: &[Column]) -> String {
    let mut out = String::new();
    let cell = |c: Cell| c.map_or("never".to_string(), |t| format!("{t:.2} s"));
    for (title, limit, pick) in [
        (
            "one bad sample",
            SINGLE_LIMIT_S,
            (|c: &Column| c.single) as fn(&Column) -> [[Cell; 4]; 7],
        ),
        (
            "a burst of 1000 bad samples",
            BURST_LIMIT_S,
            |c: &Column| c.burst,
        ),
    ] {
        let _ = writeln!(
            out,
            "\nTime back in the 5 % band after {title} (limit {limit} s; worst of both axes):\n"
        );
        let _ = write!(out, "| bad value | input |");
        for c in columns {
            let _ = write!(out, " {} |", c.name);
        }
        let _ = write!(out, "\n|---|---|");
        for _ in columns {
            let _ = write!(out, "---|");
        }
        out.push('\n');
        for (k, (class, _)) in CLASSES.iter().enumerate() {
            for (q, quantity) in Quantity::ALL.into_iter().enumerate() {
                let _ = write!(out, "| {class} | {} |", quantity.as_str());
                for c in columns {
                    let _ = write!(out, " {} |", cell(pick(c)[k][q]));
                }
                out.push('\n');
            }
        }
    }
    out
}

#[test]
fn every_controller_recovers_from_every_class_of_bad_sample() {
    let trms = |controller| Loop {
        plant: Trms::default(),
        x: [0.0; 4],
        controller,
        reference: [1.0, 1.0],
        dt: 0.001,
    };
    let tras = |controller| Loop {
        plant: Tras::default(),
        x: [0.0; 6],
        controller,
        reference: [0.8, 0.3],
        dt: 0.01,
    };
    let columns = [
        column(
            "fuzzy (TRMS)",
            trms(Any::Fuzzy(FuzzyController::taskin(0.001))),
        ),
        column(
            "FF+LQR+PID (TRMS)",
            trms(Any::Lqr(LqrPid::new(0.001, LqrPidConfig::TASKIN).unwrap())),
        ),
        column(
            "DILQRC (TRAS)",
            tras(Any::Dilqr(Box::new(
                Dilqr::new(0.01, dilqr_paper_config(0.01).unwrap()).unwrap(),
            ))),
        ),
        column(
            "CCPIDC (TRAS)",
            tras(Any::Ccpid(
                CrossCoupledPid::new(0.01, CrossCoupledPidConfig::TRAS).unwrap(),
            )),
        ),
    ];
    let table = render(&columns);
    println!("{table}");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target");
    let _ = std::fs::create_dir_all(&dir);
    let _ = std::fs::write(dir.join("recovery-table.md"), &table);

    let mut failures = Vec::new();
    for c in &columns {
        for (k, (class, _)) in CLASSES.iter().enumerate() {
            for (q, quantity) in Quantity::ALL.into_iter().enumerate() {
                for (what, got, limit) in [
                    ("one sample", c.single[k][q], SINGLE_LIMIT_S),
                    ("burst", c.burst[k][q], BURST_LIMIT_S),
                ] {
                    let limit = if reference_held(class, quantity) {
                        0.0
                    } else {
                        limit
                    };
                    if !got.is_some_and(|t| t <= limit) {
                        failures.push(format!(
                            "{}: {what} of {class} in the {}: {got:?}",
                            c.name,
                            quantity.as_str()
                        ));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
