//! The check in memory, start to end: a simulated board (the firmware runtime built from the
//! believed rig file, the true rig's plant, encoders and wiring) behind an in-memory port,
//! the check's own session and pulses in lockstep, the analysis and the report. The faults
//! are put into the true rig only; the check sees the board's answers, as on a rig.

use std::collections::VecDeque;
use std::io::{Read, Write};
use std::time::Duration;

use twinrotor_link::{FrameDecoder, MAX_FRAME_LEN, encode};
use twinrotor_plant::Plant;
use twinrotor_rig::{PlantKind, Rig, paper_text};

use super::analyse::{Analysis, Belief, Rest, analyse};
use super::procedure::{Plan, run_pulses};
use super::report::{Item, Keys, Report, Verdict, report};
use crate::controllers::ControllerId;
use crate::pil::link::Port;
use crate::pil::pulses::{CheckSession, Pacing};
use crate::pil::sim_board::{SimBoard, SimRig};
use crate::pil::{HostRuntime, LinkTarget, Timeouts};

/// A simulated board as a byte stream: frames written to it are answered at once.
struct Memory<const N: usize, P> {
    board: SimBoard<N, P>,
    decoder: FrameDecoder,
    out: VecDeque<u8>,
}

impl<const N: usize, P: Plant<N>> Read for Memory<N, P> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.out.is_empty() {
            return Err(std::io::ErrorKind::WouldBlock.into());
        }
        let n = buf.len().min(self.out.len());
        for (b, byte) in buf.iter_mut().zip(self.out.drain(..n)) {
            *b = byte;
        }
        Ok(n)
    }
}

impl<const N: usize, P: Plant<N>> Write for Memory<N, P> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        for &byte in bytes {
            if let Some(frame) = self.decoder.push(byte)
                && let Ok(Some(reply)) = self.board.answer(frame)
            {
                let mut buf = [0u8; MAX_FRAME_LEN];
                let frame = encode(&reply, &mut buf).map_err(std::io::Error::other)?;
                self.out.extend(frame.iter().copied());
            }
        }
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl<const N: usize, P: Plant<N>> Port for Memory<N, P> {
    fn set_read_timeout(&mut self, _: Duration) -> std::io::Result<()> {
        Ok(())
    }
}

/// A rig file of `kind` from its paper rig's text with each `(from, to)` replaced.
pub(super) fn rig(kind: PlantKind, edits: &[(&str, &str)]) -> Rig {
    let text = edits
        .iter()
        .fold(paper_text(kind).to_string(), |t, (from, to)| {
            assert!(t.contains(from), "{from:?} is not in the paper rig");
            t.replacen(from, to, 1)
        });
    Rig::from_toml(&text).unwrap()
}

/// The check's session against `board`, in lockstep, and its analysis.
fn session<const N: usize, P: Plant<N>>(board: SimBoard<N, P>, belief: &Rig) -> (Analysis, Report) {
    let port = Memory {
        board,
        decoder: FrameDecoder::new(),
        out: VecDeque::new(),
    };
    let timeouts = Timeouts {
        frame: Duration::from_millis(200),
        ..Timeouts::PIL
    };
    let mut target = LinkTarget::new(port, timeouts, false);
    let check = belief.check.clone().unwrap();
    let b = Belief::of(belief).unwrap();
    let dt = belief.control.period_s;
    let plan = Plan::new(
        dt,
        check.pulse_s,
        if b.layout.kind == PlantKind::Trms {
            1.5
        } else {
            3.0
        },
        2.0,
    );
    let mut never = || false;
    let mut session = CheckSession::new(
        &mut target,
        Pacing::Lockstep,
        dt,
        timeouts.frame,
        &mut never,
    );
    let note = run_pulses(&mut session, &b, &check.command, &plan, &|_| {}).unwrap();
    session.finish().unwrap();
    let analysis = analyse(&b, &session.recording);
    let mut verdict = report(&b, &analysis, &Keys::of(belief));
    verdict.notes.extend(note);
    (analysis, verdict)
}

/// The check of a board built from `belief` on the rig `truth`.
pub(super) fn check(belief: &Rig, truth: &Rig) -> (Analysis, Report) {
    let controller = match belief.kind() {
        PlantKind::Trms => ControllerId::Lqr,
        PlantKind::Tras => ControllerId::Ccpid,
    };
    let runtime = HostRuntime::for_rig(controller, belief).unwrap();
    let dt = belief.control.period_s;
    let wiring = (belief.actuator.reversed, truth.actuator.reversed);
    match belief.kind() {
        PlantKind::Trms => {
            let plant = crate::rig::trms(truth).unwrap();
            let sim = SimRig::wired(plant, plant.rest_state(), wiring.0, wiring.1);
            session(SimBoard::new(runtime, sim, dt, 1), belief)
        }
        PlantKind::Tras => {
            let plant = crate::rig::tras(truth, false).unwrap();
            let sim = SimRig::wired(plant, plant.rest_state(), wiring.0, wiring.1);
            session(SimBoard::new(runtime, sim, dt, 1), belief)
        }
    }
}

/// The verdict of `item` of `axis`.
fn verdict(r: &Report, axis: usize, item: Item) -> Verdict {
    r.findings
        .iter()
        .find(|f| f.axis == axis && f.item == item)
        .map(|f| f.verdict)
        .unwrap()
}

/// The items that failed, as (axis, item).
fn failed(r: &Report) -> Vec<(usize, Item)> {
    r.findings
        .iter()
        .filter(|f| matches!(f.verdict, Verdict::Fault | Verdict::Unknown))
        .map(|f| (f.axis, f.item))
        .collect()
}

/// The Taskin rig file with each `(from, to)` replaced.
fn trms(edits: &[(&str, &str)]) -> Rig {
    rig(PlantKind::Trms, edits)
}

/// The INTECO rig file hanging at its gravity equilibrium (`G(α) = 0`, −0.4911 rad), with each
/// `(from, to)` replaced.
fn hanging_tras(edits: &[(&str, &str)]) -> Rig {
    let mut all = vec![("rest_angle = [0.0, 0.0]", "rest_angle = [0.0, -0.4911]")];
    all.extend_from_slice(edits);
    rig(PlantKind::Tras, &all)
}

const ENCODERS: &str = "reversed = [false, false]       #";
const MOTORS: &str = "reversed = [false, false]   #";

#[test]
fn a_trms_rig_as_its_rig_file_says_passes() {
    let paper = Rig::paper(PlantKind::Trms);
    let (a, r) = check(&paper, &paper);
    assert!(r.passed(), "{:#?}", r.lines());
    // Gravity makes every sign known: nothing else would look the same.
    assert!(a.signs.alternatives.is_empty());
    assert_eq!(
        a.ratio.map(|r| r.map(|r| (r - 1.0).abs() < 0.01)),
        [Some(true); 2]
    );
    assert!(failed(&r).is_empty());
}

#[test]
fn a_reversed_pitch_encoder_and_motor_together_are_both_named() {
    let truth = trms(&[
        (ENCODERS, "reversed = [true, false]       #"),
        (MOTORS, "reversed = [true, false]   #"),
    ]);
    let (_, r) = check(&Rig::paper(PlantKind::Trms), &truth);
    assert_eq!(
        failed(&r),
        [(0, Item::Encoder), (0, Item::Motor)],
        "{:#?}",
        r.lines()
    );
}

#[test]
fn a_hanging_tras_is_known_up_to_one_common_sign_and_says_so() {
    let file = hanging_tras(&[]);
    let (a, r) = check(&file, &file);
    assert!(r.passed(), "{:#?}", r.lines());
    assert_eq!(a.signs.alternatives, vec![[-1.0; 4]]);
    assert!(
        r.notes.iter().any(|n| n.contains("cannot tell")),
        "{:?}",
        r.notes
    );
    // A reversed vertical encoder is found (and the same common sign noted).
    let (_, r) = check(
        &file,
        &hanging_tras(&[(ENCODERS, "reversed = [false, true]       #")]),
    );
    assert_eq!(failed(&r), [(1, Item::Encoder)], "{:#?}", r.lines());
    assert!(r.cause().contains("set [encoder] reversed[1] = true"));
}

#[test]
fn a_rest_angle_the_model_cannot_rest_at_is_named_with_where_it_rests() {
    // The rig file says −0.79 rad, but the free beam hangs at −0.49: the rig rests there.
    let file = hanging_tras(&[("rest_angle = [0.0, -0.4911]", "rest_angle = [0.0, -0.7911]")]);
    let (a, r) = check(&file, &hanging_tras(&[]));
    let Rest::NoRest { rests_at: Some(at) } = a.rest else {
        panic!("{:?}", a.rest)
    };
    // Near the equilibrium of G(α) (the model's azimuth keeps a slow spin after the fall, whose
    // centrifugal term moves it by 0.02 rad).
    assert!((at + 0.4911).abs() < 0.03, "{at}");
    assert_eq!(verdict(&r, 1, Item::Rest), Verdict::Fault);
    assert!(
        r.cause().contains("set [encoder] rest_angle[1] = -0.5"),
        "{}",
        r.cause()
    );
}

#[test]
fn a_pulse_the_board_refuses_ends_the_pulses_and_fails_the_check() {
    // The firmware built from a rig file whose pitch reading starts outside [plausibility]:
    // it never has valid readings, so no pulse runs.
    let file = trms(&[("rest_angle = [0.0, 0.0]", "rest_angle = [2.0, 0.0]")]);
    let truth = trms(&[("rest_angle = [0.0, 0.0]", "rest_angle = [2.0, 0.0]")]);
    let mut tight = file.clone();
    tight.plausibility.angle[0] = [-1.0, 1.0];
    let (a, r) = check(&tight, &truth);
    assert!(a.windows.is_empty());
    assert!(!r.passed());
    assert!(
        r.notes.iter().any(|n| n.contains("valid readings")),
        "{:?}",
        r.notes
    );
}

#[test]
fn the_dead_bands_are_estimated_from_the_delay_of_the_first_counts() {
    // 2 V on the pitch motor, 0.5 V on the yaw motor: the rig file says none.
    let truth = trms(&[("dead_band = [0.0, 0.0]", "dead_band = [2.0, 0.5]")]);
    let (a, r) = check(&Rig::paper(PlantKind::Trms), &truth);
    let [pitch, yaw] = a.dead_band.map(Option::unwrap);
    // Each within its stated uncertainty (a few periods of the ramps, 18 V and 6 V over 800).
    assert!(
        (pitch.estimate - 2.0).abs() <= pitch.uncertainty,
        "{pitch:?}"
    );
    assert!((yaw.estimate - 0.5).abs() <= yaw.uncertainty, "{yaw:?}");
    assert!(
        pitch.uncertainty < 0.2 && yaw.uncertainty < 0.05,
        "{pitch:?} {yaw:?}"
    );
    // The suggested value is the estimate, within its uncertainty of the truth.
    let fixes: Vec<&str> = r.findings.iter().filter_map(|f| f.fix.as_deref()).collect();
    let suggested: f64 = fixes
        .iter()
        .find_map(|x| x.strip_prefix("consider [actuator] dead_band[0] = "))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{fixes:?}"));
    assert!(
        (suggested - 2.0).abs() <= pitch.uncertainty + 0.005,
        "{fixes:?}"
    );
    // A dead band is a note: it does not fail the check.
    assert!(r.passed(), "{:#?}", r.lines());
}

/// The Taskin rig file has no stops (the beam falls from its rest angle when the first pulse
/// starts, held there until then like the simulated rig): gravity still makes every sign
/// measurable, and the rest angle shows where the beam hangs in the end.
#[test]
fn each_fault_of_a_trms_without_stops_is_named() {
    let cases: [(&str, &str, &str); 10] = [
        (
            ENCODERS,
            "reversed = [true, false]       #",
            "set [encoder] reversed[0] = true",
        ),
        (
            ENCODERS,
            "reversed = [false, true]       #",
            "set [encoder] reversed[1] = true",
        ),
        (
            MOTORS,
            "reversed = [true, false]   #",
            "set [actuator] reversed[0] = true",
        ),
        (
            MOTORS,
            "reversed = [false, true]   #",
            "set [actuator] reversed[1] = true",
        ),
        (
            "counts_per_rev = [4096, 8192]",
            "counts_per_rev = [16384, 8192]",
            "set [encoder] counts_per_rev[0] = 16384",
        ),
        (
            "counts_per_rev = [4096, 8192]",
            "counts_per_rev = [1024, 8192]",
            "set [encoder] counts_per_rev[0] = 1024",
        ),
        (
            "counts_per_rev = [4096, 8192]",
            "counts_per_rev = [4096, 32768]",
            "set [encoder] counts_per_rev[1] = 32768",
        ),
        (
            "counts_per_rev = [4096, 8192]",
            "counts_per_rev = [4096, 2048]",
            "set [encoder] counts_per_rev[1] = 2048",
        ),
        (
            "rest_angle = [0.0, 0.0]",
            "rest_angle = [-0.3, 0.0]",
            "set [encoder] rest_angle[0] = -0.30",
        ),
        (
            "rest_angle = [0.0, 0.0]",
            "rest_angle = [0.3, 0.0]",
            "set [encoder] rest_angle[0] = 0.30",
        ),
    ];
    let paper = Rig::paper(PlantKind::Trms);
    for (from, to, fix) in cases {
        let (_, r) = check(&paper, &trms(&[(from, to)]));
        assert!(
            !r.passed() && r.cause().contains(fix),
            "{to}: {:#?}",
            r.lines()
        );
    }
}
