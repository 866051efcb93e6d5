//! The check's verdict: per axis one line for each of encoder direction, motor polarity,
//! counts per revolution, rest angle and dead band, then whether the rig is safe to arm; a
//! failed item names the rig-file key to change.

use super::analyse::{Analysis, Belief, Rest, SCALE_TOLERANCE};
use super::compare::power_of_two;
use super::signs::{Assignment, Unknown};

/// A rest angle this far from the rig file's fails the check, rad: what a 10 % error of the
/// model's `m g l / K_pp` alone moves the lift-off estimate by near −0.7 rad.
pub const REST_TOLERANCE: f64 = 0.1;

/// How one item came out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// As the rig file says.
    Ok,
    /// Not as the rig file says: the check fails.
    Fault,
    /// Could not be measured, and the check needs it: the check fails.
    Unknown,
    /// A measurement to note; it does not decide the check.
    Note,
}

/// What an item is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Item {
    /// The encoder's counting direction.
    Encoder,
    /// The motor's wiring.
    Motor,
    /// The encoder's counts per revolution.
    Counts,
    /// The axis' rest angle.
    Rest,
    /// The motor's dead band.
    DeadBand,
}

impl Item {
    /// The item's name in a report line.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Encoder => "encoder direction",
            Self::Motor => "motor polarity",
            Self::Counts => "counts per revolution",
            Self::Rest => "rest angle",
            Self::DeadBand => "dead band",
        }
    }
}

/// One line of the report.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    /// The axis (and its motor).
    pub axis: usize,
    /// What about it.
    pub item: Item,
    /// The verdict.
    pub verdict: Verdict,
    /// What was found, in words.
    pub text: String,
    /// For a fault: what to change, e.g. `set [encoder] reversed[0] = true`.
    pub fix: Option<String>,
}

/// The whole verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// The axes' names.
    pub axes: [&'static str; 2],
    /// Every finding, axis by axis.
    pub findings: Vec<Finding>,
    /// What went wrong on the way (a refused pulse, a failsafe), in words.
    pub notes: Vec<String>,
}

impl Report {
    /// No fault and nothing unknown.
    pub fn passed(&self) -> bool {
        self.findings
            .iter()
            .all(|f| matches!(f.verdict, Verdict::Ok | Verdict::Note))
    }

    /// The report's lines: one per finding, the notes, and the final verdict.
    pub fn lines(&self) -> Vec<String> {
        let mut lines: Vec<String> = self
            .findings
            .iter()
            .map(|f| {
                let label = match f.verdict {
                    Verdict::Ok => "ok",
                    Verdict::Fault => "FAULT",
                    Verdict::Unknown => "NOT CHECKED",
                    Verdict::Note => "note",
                };
                let fix = f
                    .fix
                    .as_ref()
                    .map_or(String::new(), |fix| format!(": {fix}"));
                format!(
                    "{} {}: {label}: {}{fix}",
                    self.axes[f.axis],
                    f.item.name(),
                    f.text
                )
            })
            .collect();
        lines.extend(self.notes.iter().map(|n| format!("note: {n}")));
        lines.push(if self.passed() {
            "safe to arm: yes (every direction, polarity and encoder resolution as the rig file \
             says)"
                .into()
        } else {
            format!(
                "safe to arm: NO: {}; then rebuild the firmware and run `board check` again",
                self.cause()
            )
        });
        lines
    }

    /// The failed items in one line: each one's finding and the key to change.
    pub fn cause(&self) -> String {
        let failed: Vec<String> = self
            .findings
            .iter()
            .filter(|f| matches!(f.verdict, Verdict::Fault | Verdict::Unknown))
            .map(|f| {
                let fix = f
                    .fix
                    .as_ref()
                    .map_or(String::new(), |fix| format!(": {fix}"));
                let axis = self.axes[f.axis];
                match f.item {
                    Item::Encoder => format!("{axis} encoder {}{fix}", f.text),
                    Item::Motor => format!("{axis} motor {}{fix}", f.text),
                    item => format!("{axis} {}: {}{fix}", item.name(), f.text),
                }
            })
            .collect();
        failed.join("; ")
    }
}

/// The rig file's values the report names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keys {
    /// `[encoder] reversed`.
    pub encoder_reversed: [bool; 2],
    /// `[actuator] reversed`.
    pub motor_reversed: [bool; 2],
    /// The command unit (`V`, or empty for normalised commands).
    pub unit: &'static str,
}

impl Keys {
    /// The keys of `rig`.
    pub fn of(rig: &twinrotor_rig::Rig) -> Self {
        Self {
            encoder_reversed: rig.encoder.reversed,
            motor_reversed: rig.actuator.reversed,
            unit: match rig.kind() {
                twinrotor_rig::PlantKind::Trms => " V",
                twinrotor_rig::PlantKind::Tras => "",
            },
        }
    }
}

/// The unknowns `alternative` has the other way round than the rig file, in words.
fn flipped(belief: &Belief, alternative: &Assignment) -> String {
    let axes = belief.layout.axes();
    let names: Vec<String> = (0..2)
        .filter(|i| alternative[*i] < 0.0)
        .map(|i| format!("the {}", belief.layout.motors[i]))
        .chain(
            (0..2)
                .filter(|j| alternative[2 + j] < 0.0)
                .map(|j| format!("the {} encoder", axes[j])),
        )
        .collect();
    if names.is_empty() {
        "everything as the rig file says".into()
    } else {
        format!(
            "{} the other way round than the rig file says",
            names.join(", ")
        )
    }
}

/// The direction finding of `u` (an encoder or a motor of axis `axis`).
fn direction(belief: &Belief, a: &Analysis, keys: &Keys, u: Unknown, axis: usize) -> Finding {
    let (item, key, believed, what) = match u {
        Unknown::Motor(i) => (
            Item::Motor,
            format!("[actuator] reversed[{i}]"),
            keys.motor_reversed[i],
            // "pitch motor", but "vertical motor (the main rotor)".
            match belief.layout.motors[i] {
                name if name.starts_with(belief.layout.axes()[i]) => "turns the other way".into(),
                name => format!("(the {name}) turns the other way"),
            },
        ),
        Unknown::Encoder(j) => (
            Item::Encoder,
            format!("[encoder] reversed[{j}]"),
            keys.encoder_reversed[j],
            "counts the other way".to_string(),
        ),
    };
    let slot = match u {
        Unknown::Motor(i) => i,
        Unknown::Encoder(j) => 2 + j,
    };
    let s = &a.signs;
    let finding = |verdict, text: String, fix: Option<String>| Finding {
        axis,
        item,
        verdict,
        text,
        fix,
    };
    if !s.touched(u) {
        let ran = match u {
            Unknown::Motor(i) => a.windows.iter().any(|w| w.motor == i),
            Unknown::Encoder(_) => !a.windows.is_empty(),
        };
        let why = if ran {
            "not measured: no pulse moved it as the model predicts"
        } else {
            "not measured: its pulse did not run (see the notes)"
        };
        return finding(Verdict::Unknown, why.into(), None);
    }
    let reversed = s.sign(u) < 0.0;
    let alike = s
        .alternatives
        .iter()
        .any(|alt| alt[slot] != s.best[slot])
        .then_some(" (up to a sign that cannot be measured: see the note)".to_string());
    match (reversed, alike) {
        (false, None) => finding(Verdict::Ok, "as the rig file says".into(), None),
        (false, Some(alike)) => finding(Verdict::Ok, format!("as the rig file says{alike}"), None),
        (true, alike) => finding(
            Verdict::Fault,
            format!("{what}{}", alike.unwrap_or_default()),
            Some(format!("set {key} = {}", !believed)),
        ),
    }
}

/// The counts finding of `axis`.
fn counts(belief: &Belief, a: &Analysis, axis: usize) -> Finding {
    let finding = |verdict, text: String, fix| Finding {
        axis,
        item: Item::Counts,
        verdict,
        text,
        fix,
    };
    if axis == belief.layout.gravity && matches!(a.rest, Rest::NoRest { .. } | Rest::Stuck) {
        return finding(
            Verdict::Unknown,
            "not judged: the model's beam moves where the rig's rests (see the rest angle)".into(),
            None,
        );
    }
    let Some(r) = a.ratio[axis] else {
        return finding(
            Verdict::Unknown,
            "not measured: the axis did not move as far as the model predicts in any pulse".into(),
            None,
        );
    };
    let cpr = belief.counts_per_rev[axis];
    let (n, off) = power_of_two(r);
    if off.abs() > SCALE_TOLERANCE || n.abs() > 2 {
        return finding(
            Verdict::Fault,
            format!(
                "moved {r:.2}× as far as the model predicts: neither the rig file's counts nor a \
                 ×2/×4 or ÷2/÷4 of them; the model (or the rest angle) is off: identify the rig \
                 (docs/identification.md) and check again"
            ),
            None,
        );
    }
    if n == 0 {
        return finding(
            Verdict::Ok,
            format!("moved {r:.2}× as far as the model of {cpr} counts predicts"),
            None,
        );
    }
    let actual = if n > 0 { cpr << n } else { cpr >> -n };
    let factor = if n > 0 {
        format!("×{}", 1 << n)
    } else {
        format!("÷{}", 1 << -n)
    };
    finding(
        Verdict::Fault,
        format!(
            "moved {r:.2}× as far as predicted: the encoder has {factor} the rig file's counts"
        ),
        Some(format!("set [encoder] counts_per_rev[{axis}] = {actual}")),
    )
}

/// The rest-angle finding of `axis`.
fn rest(belief: &Belief, a: &Analysis, keys: &Keys, axis: usize) -> Finding {
    let finding = |verdict, text: String, fix| Finding {
        axis,
        item: Item::Rest,
        verdict,
        text,
        fix,
    };
    if axis != belief.layout.gravity {
        return finding(
            Verdict::Note,
            format!(
                "not measured: no gravity on the {} axis, its zero is where the board powered up",
                belief.layout.axes()[axis]
            ),
            None,
        );
    }
    let file = belief.rest_angle[axis];
    let (angle, how) = match a.rest {
        Rest::NotMeasured(why) => {
            return finding(Verdict::Note, format!("not measured: {why}"), None);
        }
        Rest::LiftOff {
            observed,
            predicted,
            angle,
        } => (
            angle,
            format!(
                "leaves its stop at {observed:.2}{u} of the ramp, the model at {predicted:.2}{u}",
                u = keys.unit
            ),
        ),
        Rest::Hang { angle } => (angle, "from where the beam hangs at the end".to_string()),
        Rest::Stuck => {
            return finding(
                Verdict::Fault,
                format!(
                    "the beam did not leave its stop, the model's does: it rests higher than \
                     {file:.2} rad (gravity presses it harder), or the motor is weaker than the \
                     model's"
                ),
                Some(format!(
                    "measure where the beam rests and set [encoder] rest_angle[{axis}] and that \
                     bound of [stops] {}",
                    belief.layout.axes()[axis]
                )),
            );
        }
        Rest::NoRest { rests_at } => {
            let goes = rests_at.map_or("does not come to rest".to_string(), |a| {
                format!("comes to rest at {a:.2} rad")
            });
            return finding(
                Verdict::Fault,
                format!(
                    "the model's beam cannot rest at {file:.2} rad, where the rig's did: with the \
                     motors off it {goes} (no stop at the rest angle in the model)"
                ),
                Some(match rests_at {
                    Some(a) => format!(
                        "set [encoder] rest_angle[{axis}] = {a:.2} if the beam hangs free, or \
                         add the stop it rests on to [stops] {}",
                        belief.layout.axes()[axis]
                    ),
                    None => format!(
                        "set [encoder] rest_angle[{axis}] to where the beam rests at power-up"
                    ),
                }),
            );
        }
    };
    if (angle - file).abs() <= REST_TOLERANCE {
        finding(
            Verdict::Ok,
            format!("{how}: {angle:.2} rad (rig file {file:.2})"),
            None,
        )
    } else {
        // The beam rests on its stop: the stop is where the rest angle is.
        let stop = if belief.model.stop_at(axis, file) {
            format!(" and that bound of [stops] {}", belief.layout.axes()[axis])
        } else {
            String::new()
        };
        finding(
            Verdict::Fault,
            format!("is {angle:.2} rad, not {file:.2} ({how})"),
            Some(format!(
                "set [encoder] rest_angle[{axis}] = {angle:.2}{stop}"
            )),
        )
    }
}

/// The dead-band finding of motor `motor`.
fn dead_band(belief: &Belief, a: &Analysis, keys: &Keys, motor: usize) -> Finding {
    let file = belief.dead_band[motor];
    let (text, fix) = match a.dead_band[motor] {
        None => (
            format!(
                "not measured (the {} axis did not start to move during the ramp)",
                belief.layout.axes()[belief.layout.free]
            ),
            None,
        ),
        Some(d) => {
            // A negative estimate is the model's error (the rig moves earlier than the model
            // does without any dead band).
            let est = d.estimate.max(0.0);
            let text = format!(
                "{est:.3} ± {:.3}{u} (rig file {file:.3}{u})",
                d.uncertainty,
                u = keys.unit
            );
            let fix = ((est - file).abs() > 2.0 * d.uncertainty)
                .then(|| format!("consider [actuator] dead_band[{motor}] = {est:.2}"));
            (text, fix)
        }
    };
    Finding {
        axis: motor,
        item: Item::DeadBand,
        verdict: Verdict::Note,
        text,
        fix,
    }
}

/// Judge `a` against the rig file (`belief`, `keys`).
pub fn report(belief: &Belief, a: &Analysis, keys: &Keys) -> Report {
    let mut findings = Vec::new();
    for axis in 0..2 {
        findings.push(direction(belief, a, keys, Unknown::Encoder(axis), axis));
        findings.push(direction(belief, a, keys, Unknown::Motor(axis), axis));
        findings.push(counts(belief, a, axis));
        findings.push(rest(belief, a, keys, axis));
        findings.push(dead_band(belief, a, keys, axis));
    }
    let motors = belief.layout.motors;
    let mut notes: Vec<String> = a
        .windows
        .iter()
        .filter(|w| w.failsafe)
        .map(|w| {
            format!(
                "the board went to failsafe during the {} pulse to {}{}: a reading left \
                 [plausibility] (the pulse was cut short; the model was given the same commands)",
                motors[w.motor], w.command, keys.unit
            )
        })
        .collect();
    if let Some(alt) = a.signs.alternatives.first() {
        notes.push(format!(
            "the pulses cannot tell the directions reported from these: {}; the {} beam hangs \
             free, so the check sees only products of motor and encoder signs (with the motors \
             off, lift the beam by hand: its angle must increase)",
            flipped(belief, alt),
            belief.layout.axes()[belief.layout.gravity],
        ));
    }
    if a.signs.contradicted > 0 {
        notes.push(format!(
            "{} of the sign observations disagree with the others: the model's couplings may \
             have the wrong sign",
            a.signs.contradicted
        ));
    }
    Report {
        axes: belief.layout.axes(),
        findings,
        notes,
    }
}
