//! `twinrotor-sim board`: stream a scenario's references to a board driving a real rig (the
//! NUCLEO's rig build) and record its telemetry; `board check` (`super::board_check`) first.
//!
//! Arming a rig whose motors or encoders turn the other way than its rig file says closes a
//! positive feedback loop, so `board` arms only a rig file with a passed bring-up check of its
//! constants (`crate::check::record`), unless told `--unchecked`.

use crate::cli::CliError;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use super::board_link::{CtrlC, connect};
use crate::controllers::{ControllerId, ControllerPlant as _};
use crate::pil::console::{Consoles, Notice, Schedule};
use crate::pil::exchange::{flag_names, state_name};
use crate::pil::lockstep::check_hello;
use crate::pil::params::{read_table, resolve};
use crate::pil::stream::{BoardRun, Ending, Telemetry, stream_references};
use crate::pil::{PilError, flags_text, handshake, thousands};
use crate::plot::PlotRecorder;
use crate::scenario::{PlantKind, Scenario};
use crate::signal::Signal as ScenarioSignal;
use crate::tick::{Tick, TickSink};

/// Arguments of `board`.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    /// `board check`: the bring-up check instead of a run.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The board's serial port (`--port`, `--baud`, `--hello-timeout-ms`).
    #[command(flatten)]
    pub serial: super::shared::SerialArgs,
    /// Controller the board was built with (default: the one the board announces in its
    /// Hello).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerId>,
    /// The scenario and the run length (`--scenario`, `--scenario-file`, `--duration`).
    #[command(flatten)]
    pub scenario: super::shared::ScenarioRunArgs,
    /// Write the board's telemetry as CSV to this file: one row per answered period.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Draw the telemetry as SVG: per axis the measured angle against its reference and the
    /// motor command.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// The number format the board's controller was built with (`--arith`).
    #[command(flatten)]
    pub format: super::shared::ArithArgs,
    /// Bound on each answer during arming and on the last answers, ms.
    #[arg(long, default_value_t = 500)]
    pub timeout_ms: u64,
    /// No progress bar and no status lines on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Arm without a passed `board check` of the rig file (a motor or encoder the other way
    /// round is positive feedback: the rig runs away at full command).
    #[arg(long)]
    pub unchecked: bool,
    /// Change one of the board's parameters during the run (repeatable): `PERIOD:NAME=VALUE`
    /// is sent just before the measurement of period PERIOD (from 0 at t = 0), as
    /// `run --sensor encoder --set` predicts it (names and ranges: `board params list`).
    #[arg(long = "set", value_name = "PERIOD:NAME=VALUE")]
    pub set: Vec<crate::pil::params::NamedChange>,
    /// The live view and the telemetry stream (`--live`, `--udp`, `--udp-every`).
    #[command(flatten)]
    pub view: super::live::LiveArgs,
    /// After the run, write the rig file (`--rig`, comments kept) with the board's parameter
    /// table as it was at the end (read after Disarm, before Stop): the next build flies the
    /// same gains.
    #[arg(long, value_name = "RIG.toml")]
    pub save_params: Option<PathBuf>,
    /// The rig the board's firmware was built from (`TWINROTOR_RIG`); its `board check` must
    /// have passed.
    #[command(flatten)]
    pub rig: crate::rig::RigArg,
}

/// The subcommands of `board`.
#[derive(clap::Subcommand, Debug)]
pub enum Command {
    /// The bring-up check of a rig: open-loop pulses, one motor at a time, on the disarmed
    /// board, compared with the rig file's model.
    ///
    /// Finds encoders that count the other way, motors wired the other way, encoders with
    /// ×2/×4/÷2/÷4 the rig file's counts, a wrong rest angle, and estimates the dead bands
    /// (docs/bring-up-check.md). Prints one line per axis and item and whether the rig is safe
    /// to arm; a failed item names the rig-file key to change and the command exits non-zero.
    /// A passed check is recorded next to the rig file (FILE.check): `board` arms only a rig
    /// file with one.
    Check(super::board_check::Args),
    /// The board's parameter table: list, get, set (by the board's rules) and save it into a
    /// rig file. A board's table lives for one session (until `Stop`; the NUCLEO resets): each
    /// of these commands is one (docs/live-tuning.md).
    Params(super::board_params::Args),
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
    match &args.command {
        Some(Command::Check(check)) => return super::board_check::execute(check),
        Some(Command::Params(params)) => return super::board_params::execute(params),
        None => {}
    }
    if args.scenario.start.is_some() {
        return Err(
            "--start sets where a simulated plant starts; the board's rig starts where it rests"
                .into(),
        );
    }
    // Refused before the board is touched.
    if !args.unchecked {
        let path = args.rig.rig.as_deref();
        let rig = path.map(crate::rig::read).transpose()?;
        crate::check::record::require_passed(path.zip(rig.as_ref()))?;
    }
    let csv = super::outputs::create_csv(args.csv.as_deref())?;
    super::outputs::create_plot(args.plot.as_deref())?;
    // From here on Ctrl-C (and SIGTERM) is read from a signalfd, so that the run ends with
    // Disarm and Stop rather than with the board armed.
    let mut signals = CtrlC::block()?;
    let frame_timeout = Duration::from_millis(args.timeout_ms.max(1));
    let (mut target, hello) = connect(
        &args.serial,
        frame_timeout,
        args.quiet,
        "board",
        &mut signals,
    )?;
    let kind = args.controller.unwrap_or(hello.controller);
    let rig = args.rig.load(kind.plant())?;
    let plan = super::shared::plan(
        kind,
        args.scenario.name(),
        args.scenario.file(),
        args.scenario.duration,
        rig,
    )?
    .with_arith(args.format.arith)?;
    let handshake = handshake(kind, plan.arith, &plan.rig)?;
    check_hello(&hello, handshake.controller, plan.config.dt)?;
    if args.unchecked {
        // Once the board is known to be the one to arm, just before arming it.
        eprintln!(
            "board: WARNING: --unchecked: arming without a passed bring-up check; a motor or \
             encoder the other way round runs the rig away at full command (keep a hand on the \
             power switch)"
        );
    }
    if !args.quiet && has_disturbance(&plan.scenario) {
        eprintln!(
            "board: scenario '{}' has disturbances; only its references are sent to the board",
            plan.scenario.name
        );
    }
    let table = read_table(&mut target)?;
    let mut schedule = Schedule::new(resolve(&table, &args.set)?);
    let save = match &args.save_params {
        Some(out) => Some((out, super::board_params::rig_file(&args.rig)?)),
        None => None,
    };
    let plant = plan.controller.plant();
    let mut live = args.view.start(plant, kind, table.clone())?;
    // The live view owns the terminal: no progress bar or status lines under it.
    let quiet = args.quiet || live.owns_terminal();
    let bar = super::outputs::progress_bar(plan.config.ticks(), quiet);
    // The telemetry streams to the CSV and the plot recorder as it arrives (constant memory).
    let mut csv = match csv {
        Some((file, path)) => {
            let mut out = BufWriter::new(file);
            write_csv_header(plant, &mut out)
                .map_err(|e| format!("writing {} failed: {e}", path.display()))?;
            Some((out, path))
        }
        None => None,
    };
    let mut recorder = args.plot.as_ref().map(|_| PlotRecorder::new());
    let mut sink = |row: &Telemetry| -> Result<(), PilError> {
        if let Some((out, path)) = csv.as_mut() {
            write_csv_row(row, out).map_err(|e| {
                PilError::Protocol(format!("writing {} failed: {e}", path.display()))
            })?;
        }
        if let Some(recorder) = recorder.as_mut() {
            recorder.record(&tick(row))?;
        }
        Ok(())
    };
    let mut consoles = Consoles::new();
    consoles.push(&mut schedule);
    live.join(&mut consoles);
    let result = stream_references(
        &mut target,
        hello,
        &plan.scenario,
        &plan.config,
        &handshake,
        &mut || signals.pending(),
        &mut consoles,
        save.is_some(),
        &mut |done| {
            if done == 0 && !quiet {
                bar.suspend(|| {
                    eprintln!(
                        "board: armed; streaming {} periods of '{}' (Ctrl-C ends it: Disarm, Stop)",
                        thousands(plan.config.ticks()),
                        plan.scenario.name
                    );
                });
            }
            bar.set_position(done as u64);
        },
        frame_timeout,
        &mut sink,
    );
    bar.finish_and_clear();
    drop(consoles);
    // The terminal back before anything else is printed.
    live.finish("board");
    // What was recorded is written on every way out, an error's included.
    let written = finish_outputs(csv, recorder, args.plot.as_deref(), &plan);
    let run = result?;
    written?;
    crate::outln!("{}", summary(&run, plan.config.dt));
    if let (Some((out, (path, original, rig))), Some(end)) = (save, &run.table) {
        super::board_params::save(out, path, &original, &rig, kind, plan.arith, end)?;
    }
    // A scheduled change the board refused: the run did not do what it was asked.
    let refused: Vec<String> = schedule
        .answers
        .iter()
        .filter_map(|notice| match notice {
            Notice::Refused { index, reason } => Some(format!(
                "{}: {}",
                super::board_params::name_of(&table, *index),
                reason.as_str()
            )),
            _ => None,
        })
        .collect();
    if !refused.is_empty() {
        return Err(CliError::from(format!(
            "the board refused --set {} (what was recorded is written)",
            refused.join("; ")
        )));
    }
    Ok(())
}

/// Flush the CSV and draw the plot of what was recorded.
fn finish_outputs(
    csv: Option<(BufWriter<std::fs::File>, PathBuf)>,
    recorder: Option<PlotRecorder>,
    plot_path: Option<&Path>,
    plan: &crate::pil::Plan,
) -> Result<(), CliError> {
    if let Some((mut out, path)) = csv {
        out.flush()
            .map_err(|e| format!("writing {} failed: {e}", path.display()))?;
    }
    if let (Some(path), Some(recorder)) = (plot_path, recorder) {
        plot(&recorder, &plan.scenario, plan.controller, path)?;
    }
    Ok(())
}

/// Whether any of the scenario's disturbance signals is not constantly zero.
fn has_disturbance(scenario: &Scenario) -> bool {
    scenario
        .input_disturbance
        .iter()
        .chain(&scenario.output_disturbance)
        .any(|s| *s != ScenarioSignal::Constant(0.0))
}

/// The header of the telemetry CSV: `t_s, period, r_<axis>_rad…, rdot_<axis>_rad_s…,
/// meas_<axis>_rad…, u_<axis>_<unit>…, state, faults, config_checksum`. `t_s`, `u_…` and
/// `meas_…` are the log `identify` reads; `config_checksum` changes at the period a parameter
/// change took effect.
pub fn write_csv_header(plant: PlantKind, mut out: impl Write) -> std::io::Result<()> {
    let ([a, b], u) = (plant.axes(), plant.input_unit());
    writeln!(
        out,
        "t_s,period,r_{a}_rad,r_{b}_rad,rdot_{a}_rad_s,rdot_{b}_rad_s,meas_{a}_rad,meas_{b}_rad,\
         u_{a}_{u},u_{b}_{u},state,faults,config_checksum"
    )
}

/// One row of the telemetry CSV (shortest round-trip decimals of the values as the board sent
/// them; `meas_` is the angle as the board measured it, `faults` the flag names joined by
/// `|`, `config_checksum` the board's configuration checksum in hex).
pub fn write_csv_row(row: &Telemetry, mut out: impl Write) -> std::io::Result<()> {
    let [(r0, rd0), (r1, rd1)] = row.reference.map(|(r, rd)| (f64::from(r), f64::from(rd)));
    let [m0, m1] = row.answer.angle.map(f64::from);
    let [u0, u1] = row.answer.u.map(f64::from);
    writeln!(
        out,
        "{},{},{r0},{r1},{rd0},{rd1},{m0},{m1},{u0},{u1},{},{},{:#010x}",
        row.t,
        row.period,
        state_name(row.state()),
        flag_names(row.answer.faults),
        row.checksum
    )
}

/// One answered period as a tick for the plot (the measured angle as the angle; rates
/// unknown).
fn tick(row: &Telemetry) -> Tick {
    let angle = row.answer.angle.map(f64::from);
    Tick {
        t: row.t,
        reference: row.reference.map(|(r, rd)| (f64::from(r), f64::from(rd))),
        angle,
        rate: [f64::NAN; 2],
        command: row.answer.u.map(f64::from),
        measured: angle,
    }
}

/// Draw the recorded telemetry through the one plotting path (`plot::plot_run`).
fn plot(
    recorder: &PlotRecorder,
    scenario: &Scenario,
    controller: ControllerId,
    path: &Path,
) -> Result<(), CliError> {
    let plant = controller.plant();
    let mut title = format!(
        "{} on the {} with {} (board telemetry)",
        scenario.name,
        plant.name(),
        controller.name()
    );
    if recorder.every() > 1 {
        title += &format!(" (every {}th period drawn)", recorder.every());
    }
    Ok(crate::plot::plot_run(
        path,
        plant,
        &recorder.trajectory,
        &title,
    )?)
}

/// What the run did, in words: periods sent and answered, fault flags by name with counts,
/// the board's state at the end.
pub fn summary(run: &BoardRun, dt: f64) -> String {
    let mut s = match run.ending {
        Ending::Done => format!("board: {} periods sent", thousands(run.sent)),
        Ending::Interrupted => format!(
            "board: stopped by Ctrl-C after {} periods ({:.2} s)",
            thousands(run.sent),
            run.sent as f64 * dt
        ),
        Ending::Stopped => format!(
            "board: stopped from the live view after {} periods ({:.2} s)",
            thousands(run.sent),
            run.sent as f64 * dt
        ),
    };
    s += &format!(
        " in {:.2} s wall, {} answered",
        run.wall_s,
        thousands(run.answered)
    );
    if run.missing() > 0 {
        s += &format!(", {} not answered", thousands(run.missing()));
    }
    if run.bad_frames > 0 {
        s += &format!(", {} bad frames", thousands(run.bad_frames));
    }
    s += &format!("; latest send {:.2} ms late", run.max_late_s * 1e3);
    s += &format!(
        "\nfault flags: {}",
        flags_text(&run.faults).unwrap_or_else(|| "none".into())
    );
    let (accepted, refused) = run.changes;
    if accepted + refused > 0 {
        s += &format!(
            "\nparameter changes: {accepted} accepted, {refused} refused; the board's configuration \
             checksum is 0x{:08x}",
            run.checksum
        );
    }
    s += &format!(
        "\nafter Disarm the board is {} (motors off); Stop sent",
        state_name(run.disarmed.state)
    );
    s
}
