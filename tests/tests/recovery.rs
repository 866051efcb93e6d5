//! Every controller recovers from bad samples, or latches its motors off within its hold: the
//! recovery table.
//!
//! Each controller runs on its plant (fuzzy and FF+LQR+PID on the TRMS, DILQRC and CCPIDC on
//! the TRAS; the models of `twinrotor-plant`, the controllers of `twinrotor-core` at their paper
//! or default gains, driven directly as on target) until the loop has settled at the paper's
//! step (TRMS 1 rad on both axes, TRAS 0.8 / 0.3 rad). Then one input on one axis goes bad for
//! a burst of 1, 5, 25, 100 or 1,000 periods ([`LENGTHS`]):
//!
//! - a bad value in the measured angle, the measured rate, the reference angle or the
//!   reference rate ([`VALUES`]: NaN, ±∞, ±1e30, 1e3 rad or rad/s, and a subnormal 1e-40:
//!   finite and in every range; in a measured angle a jump to ~0, in a reference a legitimate
//!   move of the reference to ~0 and back);
//! - "NaN then wrong": the measured angle reads NaN for the burst, then 0 rad (in range, and in
//!   reach of the last accepted angle after a long enough gap) for one more period;
//! - "stuck": the measured angle stays at its value of the burst's first period.
//!
//! Each burst runs twice: with the plant **driven** (it moves under whatever the controller
//! commands, held or not) and **frozen** (the plant's state does not change during the burst,
//! as for a sensor that fails while the rig is still).
//!
//! Each cell ends in one of three outcomes:
//! - **recovered**: measured from the end of the burst, both axes are back inside the 5 % band
//!   around the step (5 % of each axis' step) within [`RECOVERY_LIMIT_S`], and stay inside for
//!   [`STAY_S`] more;
//! - **latched**: the controller's hold expired ([`Controller::latched`]) no later than
//!   [`Plausibility::hold_s`] after its first rejected measurement, and it commanded zero on
//!   every period from then on;
//! - **neither**: anything else. The requirement is no "neither" cell.
//!
//! Asserted in every cell besides: a command is never held over rejected measurements for more
//! than the hold; and, unless the cell latched (motors off: the beam falls by gravity), no
//! angle leaves the plausible range ([`Plausibility::angle`]) after the burst starts.
//!
//! The table (outcome counts per controller, class, input and mode; the worst recovery time) is
//! printed (`--nocapture`) and written to `target/recovery-table.md`.

use std::fmt::Write as _;

use rayon::prelude::*;
use twinrotor_core::dilqr::Dilqr;
use twinrotor_core::fuzzy::FuzzyController;
use twinrotor_core::lqr::LqrPid;
use twinrotor_core::pid::CrossCoupledPid;
use twinrotor_core::{Command, Controller, Measurement, Plausibility, Quantity, Reference};
use twinrotor_plant::{Plant, step_zoh};
use twinrotor_sim::controllers::dilqr_paper_config;

/// Burst lengths, periods.
const LENGTHS: [usize; 5] = [1, 5, 25, 100, 1000];
/// Time allowed to get back in band after the burst, s.
const RECOVERY_LIMIT_S: f64 = 5.0;
/// How long the response must then stay in band (observed), s.
const STAY_S: f64 = 5.0;
/// Settling time before the injection, s (the slowest, FF+LQR+PID, settles in 8.4 s).
const SETTLE_S: f64 = 20.0;

/// The bad values, with their names in the table.
const VALUES: [(&str, f32); 7] = [
    ("NaN", f32::NAN),
    ("+inf", f32::INFINITY),
    ("-inf", f32::NEG_INFINITY),
    ("+1e30", 1e30),
    ("-1e30", -1e30),
    ("1e3", 1e3),
    ("subnormal 1e-40", 1e-40),
];

/// What goes wrong during a burst.
#[derive(Clone, Copy, Debug)]
enum Class {
    /// `VALUES[i]` in one input.
    Value(usize),
    /// NaN in the measured angle, then one period of 0 rad.
    NanThenWrong,
    /// The measured angle frozen at its first value.
    Stuck,
}

impl Class {
    fn all() -> impl Iterator<Item = Self> {
        (0..VALUES.len())
            .map(Self::Value)
            .chain([Self::NanThenWrong, Self::Stuck])
    }

    fn name(self) -> &'static str {
        match self {
            Self::Value(i) => VALUES[i].0,
            Self::NanThenWrong => "NaN then 0 rad",
            Self::Stuck => "stuck",
        }
    }

    /// The inputs this class is injected into.
    fn quantities(self) -> &'static [Quantity] {
        match self {
            Self::Value(_) => &Quantity::ALL,
            Self::NanThenWrong | Self::Stuck => &[Quantity::Angle],
        }
    }
}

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

/// A loop of one controller on its plant, at a constant step reference.
#[derive(Clone)]
struct Loop<P: Plant<N>, const N: usize> {
    plant: P,
    x: [f64; N],
    controller: Any,
    plausibility: Plausibility,
    reference: [f32; 2],
    dt: f64,
}

/// One injected period: which input of which axis reads what.
#[derive(Clone, Copy)]
struct Bad {
    quantity: Quantity,
    axis: usize,
    value: f32,
}

/// What one period did.
struct Period {
    command: Command,
    /// The controller rejected the measurement (not only the reference).
    measurement_rejected: bool,
}

impl<P: Plant<N> + Clone + Sync, const N: usize> Loop<P, N> {
    fn true_angles(&self) -> [f32; 2] {
        self.plant.angles(&self.x).map(|v| v as f32)
    }

    /// One period; `bad` replaces one input; the plant moves unless `frozen`.
    fn tick(&mut self, bad: Option<Bad>, frozen: bool) -> Period {
        let angle = self.true_angles();
        let rate = self.plant.rates(&self.x).map(|v| v as f32);
        let mut m = Measurement { angle, rate };
        let mut r = Reference {
            angle: self.reference,
            rate: [0.0; 2],
        };
        if let Some(bad) = bad {
            let target = match bad.quantity {
                Quantity::Angle => &mut m.angle,
                Quantity::Rate => &mut m.rate,
                Quantity::ReferenceAngle => &mut r.angle,
                Quantity::ReferenceRate => &mut r.rate,
            };
            target[bad.axis] = bad.value;
        }
        let controller = self.controller.controller();
        let command = controller.step(&r, &m);
        let measurement_rejected = controller
            .rejection()
            .is_some_and(|r| matches!(r.quantity, Quantity::Angle | Quantity::Rate));
        if !frozen {
            let u = command.u.map(f64::from);
            self.x = step_zoh(&self.plant, &self.x, &u, &[0.0; 2], self.dt, 1);
        }
        Period {
            command,
            measurement_rejected,
        }
    }

    /// Whether both axes are inside the 5 % band.
    fn in_band(&self) -> bool {
        let y = self.plant.angles(&self.x);
        y.iter()
            .zip(self.reference)
            .all(|(y, r)| (y - f64::from(r)).abs() <= 0.05 * f64::from(r.abs()))
    }

    /// Whether both angles are inside the plausible range.
    fn in_range(&self) -> bool {
        self.true_angles()
            .iter()
            .zip(self.plausibility.angle)
            .all(|(y, [lo, hi])| lo <= *y && *y <= hi)
    }

    fn ticks(&self, seconds: f64) -> usize {
        (seconds / self.dt).round() as usize
    }

    /// The bad input of a burst period of `class` (`stuck`: the reading it stays at).
    fn bad(class: Class, quantity: Quantity, axis: usize, stuck: f32) -> Bad {
        let value = match class {
            Class::Value(i) => VALUES[i].1,
            Class::NanThenWrong => f32::NAN,
            Class::Stuck => stuck,
        };
        Bad {
            quantity,
            axis,
            value,
        }
    }

    /// Run one cell from this settled loop.
    fn cell(
        &self,
        class: Class,
        quantity: Quantity,
        axis: usize,
        length: usize,
        frozen: bool,
    ) -> Outcome {
        let mut lp = self.clone();
        let hold = self.plausibility.hold_periods(self.dt as f32) as usize;
        let zero = Command::ZERO;
        let stuck = lp.true_angles()[axis];
        let mut held_in_a_row = 0usize;
        let mut longest_hold = 0usize;
        let mut first_rejected: Option<usize> = None;
        let mut latched_at: Option<usize> = None;
        let mut left_range = false;
        let mut observe = |lp: &Loop<P, N>, k: usize, p: &Period, latched: bool| {
            if p.measurement_rejected && !latched {
                first_rejected.get_or_insert(k);
                if p.command != zero {
                    held_in_a_row += 1;
                    longest_hold = longest_hold.max(held_in_a_row);
                }
            } else {
                held_in_a_row = 0;
            }
            if latched {
                latched_at.get_or_insert(k);
            } else if !lp.in_range() {
                left_range = true;
            }
        };
        let mut k = 0;
        let mut extra = match class {
            Class::NanThenWrong => Some(Bad {
                quantity,
                axis,
                value: 0.0,
            }),
            _ => None,
        };
        for _ in 0..length {
            let bad = Self::bad(class, quantity, axis, stuck);
            let p = lp.tick(Some(bad), frozen);
            let latched = lp.controller.controller().latched().is_some();
            observe(&lp, k, &p, latched);
            k += 1;
        }
        if let Some(bad) = extra.take() {
            // The wrong reading after the gap: the plant moves again.
            let p = lp.tick(Some(bad), false);
            let latched = lp.controller.controller().latched().is_some();
            observe(&lp, k, &p, latched);
            k += 1;
        }
        let window = lp.ticks(RECOVERY_LIMIT_S + STAY_S);
        let mut last_out = None;
        let mut zero_after_latch = true;
        for j in 0..window {
            if !lp.in_band() {
                last_out = Some(j);
            }
            let p = lp.tick(None, false);
            let latched = lp.controller.controller().latched().is_some();
            if latched && p.command != zero {
                zero_after_latch = false;
            }
            observe(&lp, k, &p, latched);
            k += 1;
        }
        let recovered = lp
            .in_band()
            .then(|| last_out.map_or(0.0, |j| (j + 1) as f64 * lp.dt));
        Outcome {
            recovered: recovered.filter(|t| *t <= RECOVERY_LIMIT_S && latched_at.is_none()),
            latched: latched_at.map(|at| {
                let from = first_rejected.unwrap_or(at);
                ((at - from) as f64 * lp.dt, zero_after_latch)
            }),
            longest_hold,
            hold,
            left_range,
            followed: matches!(class, Class::Value(6)) && quantity == Quantity::ReferenceAngle,
        }
    }
}

/// How one cell ended.
#[derive(Clone, Copy, Debug)]
struct Outcome {
    /// Time back in band after the burst, if within the limit (and not latched).
    recovered: Option<f64>,
    /// Time from the first rejected measurement to the latch, s, and whether every command
    /// after it was zero.
    latched: Option<(f64, bool)>,
    /// Longest run of periods a non-zero command was held over rejected measurements.
    longest_hold: usize,
    /// The hold, periods.
    hold: usize,
    /// An angle left the plausible range while not latched.
    left_range: bool,
    /// A plausible reference (the subnormal in a reference angle: a legitimate move to ~0 and
    /// back), followed without a rejection: the controller's own step response, not a fault.
    followed: bool,
}

impl Outcome {
    /// The latch came within the hold (one period: the step that expires it) and held zero.
    fn latched_in_time(&self, dt: f64) -> bool {
        self.latched
            .is_some_and(|(t, zero)| zero && t <= (self.hold as f64 + 1.0) * dt + 1e-9)
    }

    fn neither(&self, dt: f64) -> bool {
        if self.followed {
            // Not a fault: nothing may be held or latched.
            return self.longest_hold > 0 || self.latched.is_some();
        }
        !(self.recovered.is_some() || self.latched_in_time(dt))
            || self.longest_hold > self.hold
            || self.left_range
    }
}

struct Cell {
    controller: &'static str,
    class: Class,
    quantity: Quantity,
    axis: usize,
    length: usize,
    frozen: bool,
    dt: f64,
    outcome: Outcome,
}

fn column<P: Plant<N> + Clone + Sync + Send, const N: usize>(
    name: &'static str,
    mut lp: Loop<P, N>,
) -> Vec<Cell> {
    for _ in 0..lp.ticks(SETTLE_S) {
        lp.tick(None, false);
    }
    assert!(lp.in_band(), "{name}: not settled before the injection");
    let mut jobs = Vec::new();
    for class in Class::all() {
        for &quantity in class.quantities() {
            for axis in 0..2 {
                for length in LENGTHS {
                    for frozen in [false, true] {
                        jobs.push((class, quantity, axis, length, frozen));
                    }
                }
            }
        }
    }
    jobs.into_par_iter()
        .map(|(class, quantity, axis, length, frozen)| Cell {
            controller: name,
            class,
            quantity,
            axis,
            length,
            frozen,
            dt: lp.dt,
            outcome: lp.cell(class, quantity, axis, length, frozen),
        })
        .collect()
}

fn render(cells: &[Cell], controllers: &[&str]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\nOutcome of every burst (lengths {LENGTHS:?} periods, both axes): recovered within \
         {RECOVERY_LIMIT_S} s of the burst's end (worst time) / latched to zero within the hold \
         / neither.\n"
    );
    let _ = write!(out, "| bad input | input | plant |");
    for c in controllers {
        let _ = write!(out, " {c} |");
    }
    let _ = write!(out, "\n|---|---|---|");
    for _ in controllers {
        let _ = write!(out, "---|");
    }
    out.push('\n');
    for class in Class::all() {
        for &quantity in class.quantities() {
            for frozen in [false, true] {
                let _ = write!(
                    out,
                    "| {} | {} | {} |",
                    class.name(),
                    quantity.as_str(),
                    if frozen { "frozen" } else { "driven" }
                );
                for c in controllers {
                    let row: Vec<&Cell> = cells
                        .iter()
                        .filter(|x| {
                            x.controller == *c
                                && x.class.name() == class.name()
                                && x.quantity == quantity
                                && x.frozen == frozen
                        })
                        .collect();
                    let recovered: Vec<f64> =
                        row.iter().filter_map(|x| x.outcome.recovered).collect();
                    let latched = row
                        .iter()
                        .filter(|x| {
                            x.outcome.recovered.is_none() && x.outcome.latched_in_time(x.dt)
                        })
                        .count();
                    let neither = row.iter().filter(|x| x.outcome.neither(x.dt)).count();
                    let worst = recovered.iter().copied().fold(0.0, f64::max);
                    if row.iter().all(|x| x.outcome.followed) {
                        let _ = write!(out, " followed, not a fault |");
                        continue;
                    }
                    let _ = write!(
                        out,
                        " {} ({worst:.2} s) / {latched} / {neither} |",
                        recovered.len()
                    );
                }
                out.push('\n');
            }
        }
    }
    let _ = writeln!(
        out,
        "\nA subnormal in a reference angle is a plausible reference (a move to ~0 and back): it \
         is followed, nothing is rejected, and the time back in band is the controller's own \
         step response (asserted only to reject nothing and hold nothing)."
    );
    out
}

#[test]
fn every_burst_recovers_or_latches_within_the_hold() {
    let trms = |controller| Loop {
        plant: twinrotor_rig::papers::taskin_trms(),
        x: [0.0; 4],
        controller,
        plausibility: twinrotor_rig::papers::taskin().plausibility(),
        reference: [1.0, 1.0],
        dt: 0.001,
    };
    let tras = |controller| Loop {
        plant: twinrotor_rig::papers::inteco_tras(),
        x: [0.0; 6],
        controller,
        plausibility: twinrotor_rig::papers::inteco().plausibility(),
        reference: [0.8, 0.3],
        dt: 0.01,
    };
    let names = [
        "fuzzy (TRMS)",
        "FF+LQR+PID (TRMS)",
        "DILQRC (TRAS)",
        "CCPIDC (TRAS)",
    ];
    let mut cells = column(
        names[0],
        trms(Any::Fuzzy(FuzzyController::new(
            0.001,
            twinrotor_core::fuzzy::Taskin,
            twinrotor_rig::papers::taskin_fuzzy(),
        ))),
    );
    cells.extend(column(
        names[1],
        trms(Any::Lqr(
            LqrPid::new(0.001, twinrotor_rig::papers::taskin_lqr()).unwrap(),
        )),
    ));
    cells.extend(column(
        names[2],
        tras(Any::Dilqr(Box::new(
            Dilqr::new(0.01, dilqr_paper_config(0.01).unwrap()).unwrap(),
        ))),
    ));
    cells.extend(column(
        names[3],
        tras(Any::Ccpid(
            CrossCoupledPid::new(0.01, twinrotor_rig::papers::inteco_ccpid()).unwrap(),
        )),
    ));
    let table = render(&cells, &names);
    println!("{table}");
    let longest = |plant: &str| {
        cells
            .iter()
            .filter(|c| c.controller.contains(plant))
            .map(|c| c.outcome.longest_hold as f64 * c.dt)
            .fold(0.0, f64::max)
    };
    let holds = format!(
        "\nLongest hold of a non-zero command over rejected measurements: TRMS {:.3} s, TRAS {:.3} s (hold 0.1 s).\n",
        longest("TRMS"),
        longest("TRAS")
    );
    println!("{holds}");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target");
    let _ = std::fs::create_dir_all(&dir);
    let _ = std::fs::write(dir.join("recovery-table.md"), format!("{table}{holds}"));

    let failures: Vec<String> = cells
        .iter()
        .filter(|c| c.outcome.neither(c.dt))
        .map(|c| {
            format!(
                "{}: {} in the {} of axis {}, {} periods, plant {}: {:?}",
                c.controller,
                c.class.name(),
                c.quantity.as_str(),
                c.axis,
                c.length,
                if c.frozen { "frozen" } else { "driven" },
                c.outcome
            )
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} cells neither recovered nor latched in time:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The default hold ([`twinrotor_core::DEFAULT_HOLD_S`], 0.1 s) is short against the rigs'
/// dynamics: from each loop's settled state at the step, the worst command a controller can
/// hold (every combination of the actuator limits) moves no angle of the TRMS by 0.3 rad or
/// more (under a third of the 1.07 rad from the step to the pitch's plausible bound), nor any
/// of the TRAS by 0.01 rad or more, within the hold. The figures are printed and quoted in
/// `docs/arming.md` and next to `DEFAULT_HOLD_S`.
#[test]
fn the_default_hold_moves_the_rigs_little_under_the_worst_command() {
    assert_eq!(twinrotor_core::DEFAULT_HOLD_S, 0.1);
    let hold = 0.1;
    fn worst<P: Plant<N> + Clone + Sync, const N: usize>(
        mut lp: Loop<P, N>,
        limits: [f64; 2],
        hold: f64,
    ) -> [f64; 2] {
        for _ in 0..lp.ticks(SETTLE_S) {
            lp.tick(None, false);
        }
        let start = lp.plant.angles(&lp.x);
        let mut moved = [0.0f64; 2];
        for signs in [[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]] {
            let u = [signs[0] * limits[0], signs[1] * limits[1]];
            let mut x = lp.x;
            for _ in 0..lp.ticks(hold) {
                x = step_zoh(&lp.plant, &x, &u, &[0.0; 2], lp.dt, 1);
                for ((m, y), y0) in moved.iter_mut().zip(lp.plant.angles(&x)).zip(start) {
                    *m = m.max((y - y0).abs());
                }
            }
        }
        moved
    }
    let trms = worst(
        Loop {
            plant: twinrotor_rig::papers::taskin_trms(),
            x: [0.0; 4],
            controller: Any::Lqr(LqrPid::new(0.001, twinrotor_rig::papers::taskin_lqr()).unwrap()),
            plausibility: twinrotor_rig::papers::taskin().plausibility(),
            reference: [1.0, 1.0],
            dt: 0.001,
        },
        [24.0, 15.0],
        hold,
    );
    let tras = worst(
        Loop {
            plant: twinrotor_rig::papers::inteco_tras(),
            x: [0.0; 6],
            controller: Any::Ccpid(
                CrossCoupledPid::new(0.01, twinrotor_rig::papers::inteco_ccpid()).unwrap(),
            ),
            plausibility: twinrotor_rig::papers::inteco().plausibility(),
            reference: [0.8, 0.3],
            dt: 0.01,
        },
        [1.0, 1.0],
        hold,
    );
    println!(
        "largest angle change in {hold} s under the worst held command: TRMS {trms:?} rad, TRAS {tras:?} rad"
    );
    assert!(trms.iter().all(|m| *m < 0.3), "{trms:?}");
    assert!(tras.iter().all(|m| *m < 0.01), "{tras:?}");
    // Not trivially small: the hold is not far shorter than it needs to be.
    assert!(trms[0] > 0.05, "{trms:?}");
}
