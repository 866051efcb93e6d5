//! `twinrotor-sim board check`: the bring-up check of a rig (`crate::check`) on a disarmed
//! board: the pulses on the link (`pil::pulses`), the analysis, the report, the record.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use super::board_link::{CtrlC, connect};
use crate::check::analyse::{Belief, analyse};
use crate::check::procedure::{Plan, run_pulses};
use crate::check::record;
use crate::check::report::{Keys, report};
use crate::cli::CliError;
use crate::controllers::ControllerPlant as _;
use crate::pil::lockstep::check_hello;
use crate::pil::pulses::{CheckSession, Pacing};
use twinrotor_rig::PlantKind;

/// Arguments of `board check`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The board's serial port (`--port`, `--baud`, `--hello-timeout-ms`).
    #[command(flatten)]
    pub serial: super::shared::SerialArgs,
    /// The rig file the board's firmware was built from (`TWINROTOR_RIG`); a passed check is
    /// recorded next to it (FILE.check).
    #[arg(long, value_name = "FILE")]
    pub rig: PathBuf,
    /// How long the rig settles after each pulse with the motors off, s (default: 1.5 on a
    /// trms, 3 on a tras, whose beam swings longer).
    #[arg(long)]
    pub settle_s: Option<f64>,
    /// Bound on each answer of the board, ms.
    #[arg(long, default_value_t = 500)]
    pub timeout_ms: u64,
    /// Write the check's periods as CSV to this file: the board's answers (commands, angles,
    /// flags) next to the model's angles for the wiring found.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// No status lines on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// The default settle time of `kind`, s.
fn default_settle_s(kind: PlantKind) -> f64 {
    match kind {
        PlantKind::Trms => 1.5,
        PlantKind::Tras => 3.0,
    }
}

/// How long to offer a pulse while the board collects valid readings, s.
const READINGS_WAIT_S: f64 = 2.0;

/// Run the check.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let mut signals = CtrlC::block()?;
    let rig = crate::rig::read(&args.rig)?;
    let shown = args.rig.display().to_string();
    let check = rig.check.clone().ok_or_else(|| {
        format!(
            "{shown} has no [check] table: add one (docs/rig-file.md), rebuild the firmware \
             from it and flash it"
        )
    })?;
    let belief = Belief::of(&rig)?;
    let dt = rig.control.period_s;
    let settle_s = args.settle_s.unwrap_or(default_settle_s(rig.kind()));
    if !(settle_s.is_finite() && (0.0..=60.0).contains(&settle_s)) {
        return Err(format!("--settle-s must be 0 to 60 s, got {settle_s}").into());
    }
    let csv = super::outputs::create_csv(args.csv.as_deref())?;
    let frame_timeout = Duration::from_millis(args.timeout_ms.max(1));
    let (mut target, hello) = connect(
        &args.serial,
        frame_timeout,
        args.quiet,
        "board check",
        &mut signals,
    )?;
    if hello.controller.plant() != rig.kind() {
        return Err(format!(
            "the board runs the {} controller, a {} controller, but {shown} is a {}",
            hello.controller.name(),
            hello.controller.plant().name(),
            rig.kind().name()
        )
        .into());
    }
    check_hello(&hello, hello.controller, dt)?;

    let plan = Plan::new(dt, check.pulse_s, settle_s, READINGS_WAIT_S);
    let started = Instant::now();
    let mut interrupted = || signals.pending();
    let mut session = CheckSession::new(
        &mut target,
        Pacing::Clock,
        dt,
        frame_timeout,
        &mut interrupted,
    );
    let say = |line: String| {
        if !args.quiet {
            eprintln!("board check: {line}");
        }
    };
    let pulsed = run_pulses(&mut session, &belief, &check.command, &plan, &say);
    let pulsed = match pulsed.and_then(|refusal| session.finish().map(|()| refusal)) {
        Ok(refusal) => refusal,
        Err(e) => {
            session.abort();
            return Err(format!("{e} (motors off: Disarm and Stop sent)").into());
        }
    };
    let wall = started.elapsed().as_secs_f64();
    let recording = std::mem::take(&mut session.recording);

    let analysis = analyse(&belief, &recording);
    if let Some((file, path)) = csv {
        write_csv(file, &rig, &recording, &analysis.predicted, dt)
            .map_err(|e| format!("writing {} failed: {e}", path.display()))?;
    }
    let mut verdict = report(&belief, &analysis, &Keys::of(&rig));
    if let Some(refusal) = pulsed {
        verdict.notes.push(refusal);
    }
    crate::outln!(
        "board check of {shown} ({}): {} pulses in {wall:.1} s",
        rig.name,
        analysis.windows.len()
    );
    let lines = verdict.lines();
    for line in &lines {
        crate::outln!("{line}");
    }
    if verdict.passed() {
        let path = record::write(&args.rig, &rig, &lines)?;
        crate::outln!("board check passed: recorded in {}", path.display());
        Ok(())
    } else {
        record::remove(&args.rig)?;
        Err(format!("board check failed: {}", verdict.cause()).into())
    }
}

/// The check's periods as CSV: `t_s, period, u_…, meas_…_rad, model_…_rad, faults` (the
/// board's angle, the model's for the wiring found; an unanswered period has empty fields).
fn write_csv(
    file: std::fs::File,
    rig: &twinrotor_rig::Rig,
    recording: &crate::pil::pulses::Recording,
    predicted: &[[f64; 2]],
    dt: f64,
) -> std::io::Result<()> {
    use std::io::Write as _;
    let mut out = std::io::BufWriter::new(file);
    let ([a, b], u) = (rig.kind().axes(), rig.kind().input_unit());
    writeln!(
        out,
        "t_s,period,u_{a}_{u},u_{b}_{u},meas_{a}_rad,meas_{b}_rad,model_{a}_rad,model_{b}_rad,faults"
    )?;
    for (k, (answer, model)) in recording.periods.iter().zip(predicted).enumerate() {
        let t = k as f64 * dt;
        match answer {
            Some(x) => writeln!(
                out,
                "{t},{k},{},{},{},{},{},{},{}",
                x.u[0],
                x.u[1],
                x.angle[0],
                x.angle[1],
                model[0],
                model[1],
                crate::pil::exchange::flag_names(x.faults)
            )?,
            None => writeln!(out, "{t},{k},,,,,{},{},", model[0], model[1])?,
        }
    }
    out.flush()
}
