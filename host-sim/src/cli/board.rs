//! `twinrotor-sim board`: stream a scenario's references to a board driving a real rig (the
//! NUCLEO's rig build) and record its telemetry.

use crate::cli::CliError;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use nix::sys::signal::{SigSet, Signal};
use nix::sys::signalfd::{SfdFlags, SignalFd};
use twinrotor_link::{ArmState, Faults};

use crate::controllers::{ControllerId, ControllerPlant as _};
use crate::pil::link::SignalSafeTty;
use crate::pil::stream::{BoardRun, Ending, Telemetry, stream_references};
use crate::pil::{LinkTarget, PilError, Target, Timeouts, flags_text, handshake, thousands};
use crate::plot::PlotRecorder;
use crate::scenario::{PlantKind, Scenario};
use crate::signal::Signal as ScenarioSignal;
use crate::tick::{Tick, TickSink};

/// Arguments of `board`.
#[derive(clap::Args, Debug)]
pub struct Args {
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
    /// The rig the board's firmware was built from (`TWINROTOR_RIG`).
    #[command(flatten)]
    pub rig: crate::rig::RigArg,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
    if args.scenario.start.is_some() {
        return Err(
            "--start sets where a simulated plant starts; the board's rig starts where it rests"
                .into(),
        );
    }
    let csv = super::outputs::create_csv(args.csv.as_deref())?;
    super::outputs::create_plot(args.plot.as_deref())?;
    // From here on Ctrl-C (and SIGTERM) is read from a signalfd, so that the run ends with
    // Disarm and Stop rather than with the board armed. Blocked before any thread starts (the
    // DILQRC design runs on a thread pool), so that no thread takes the default action.
    let mut signals = CtrlC::block()?;
    let hello_timeout = Duration::from_millis(args.serial.hello_timeout_ms.max(1));
    let timeouts = Timeouts {
        // Waited for in slices, to notice Ctrl-C.
        hello: hello_timeout.min(HELLO_SLICE),
        frame: Duration::from_millis(args.timeout_ms.max(1)),
        close: Duration::ZERO,
    };
    let serial = serialport::new(&args.serial.port, args.serial.baud)
        .timeout(Duration::from_millis(100))
        .open_native()
        .map_err(|e| {
            format!(
                "opening serial port {} at {} Bd: {e}",
                args.serial.port, args.serial.baud
            )
        })?;
    let mut target = LinkTarget::new(SignalSafeTty::new(serial), timeouts, false);
    if !args.quiet {
        eprintln!(
            "board: waiting for the board's Hello on {}",
            args.serial.port
        );
    }
    let waiting = std::time::Instant::now();
    let hello = loop {
        if signals.pending() {
            return Err("interrupted while waiting for the board's Hello".into());
        }
        match target.start() {
            Err(PilError::Timeout { .. }) if waiting.elapsed() < hello_timeout => {}
            Err(PilError::Timeout { .. }) => {
                return Err(CliError::from(format!(
                    "timed out after {:.1} s waiting for the board's Hello on {}: the board did \
                     not answer (check the port, the baud rate and that the firmware was built \
                     for the rig: --features stm32f4,<controller>)",
                    hello_timeout.as_secs_f64(),
                    args.serial.port
                )));
            }
            other => break other?,
        }
    };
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
    if !args.quiet && has_disturbance(&plan.scenario) {
        eprintln!(
            "board: scenario '{}' has disturbances; only its references are sent to the board",
            plan.scenario.name
        );
    }
    let bar = super::outputs::progress_bar(plan.config.ticks(), args.quiet);
    let plant = plan.controller.plant();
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
    let result = stream_references(
        &mut target,
        hello,
        &plan.scenario,
        &plan.config,
        &handshake,
        &mut || signals.pending(),
        &mut |done| {
            if done == 0 && !args.quiet {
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
        timeouts.frame,
        &mut sink,
    );
    bar.finish_and_clear();
    let run = result?;
    if let Some((mut out, path)) = csv {
        out.flush()
            .map_err(|e| format!("writing {} failed: {e}", path.display()))?;
    }
    if let (Some(path), Some(recorder)) = (args.plot.as_deref(), recorder) {
        plot(&recorder, &plan.scenario, plan.controller, path)?;
    }
    crate::outln!("{}", summary(&run, plan.config.dt));
    Ok(())
}

/// The board's Hello is awaited in slices of this length (Ctrl-C is checked between them).
const HELLO_SLICE: Duration = Duration::from_millis(200);

/// Whether any of the scenario's disturbance signals is not constantly zero.
fn has_disturbance(scenario: &Scenario) -> bool {
    scenario
        .input_disturbance
        .iter()
        .chain(&scenario.output_disturbance)
        .any(|s| *s != ScenarioSignal::Constant(0.0))
}

/// SIGINT and SIGTERM, blocked and read from a non-blocking signalfd.
struct CtrlC(SignalFd);

impl CtrlC {
    fn block() -> Result<Self, CliError> {
        let mut mask = SigSet::empty();
        mask.add(Signal::SIGINT);
        mask.add(Signal::SIGTERM);
        mask.thread_block()
            .and_then(|()| SignalFd::with_flags(&mask, SfdFlags::SFD_NONBLOCK))
            .map(Self)
            .map_err(|e| format!("cannot catch Ctrl-C: {e}").into())
    }

    /// A signal arrived since the last call.
    fn pending(&mut self) -> bool {
        matches!(self.0.read_signal(), Ok(Some(_)))
    }
}

/// The fault flags of `faults` by name, `|`-separated (unknown bits by value).
pub fn flag_names(faults: Faults) -> String {
    (0..8)
        .map(|bit| Faults::from_bits(1 << bit))
        .filter(|flag| faults.contains(*flag))
        .map(|flag| {
            Faults::NAMED
                .iter()
                .find(|(f, _)| *f == flag)
                .map_or_else(|| format!("{:#04x}", flag.bits()), |(_, n)| (*n).into())
        })
        .collect::<Vec<_>>()
        .join("|")
}

/// The lower-case name of an arming state (CSV, summary).
pub fn state_name(state: ArmState) -> &'static str {
    match state {
        ArmState::Disarmed => "disarmed",
        ArmState::Armed => "armed",
        ArmState::Failsafe => "failsafe",
        ArmState::Checking => "checking",
    }
}

/// The header of the telemetry CSV: `t_s, period, r_<axis>_rad…, rdot_<axis>_rad_s…,
/// meas_<axis>_rad…, u_<axis>_<unit>…, state, faults`. `t_s`, `u_…` and `meas_…` are the log
/// `identify` reads.
pub fn write_csv_header(plant: PlantKind, mut out: impl Write) -> std::io::Result<()> {
    let ([a, b], u) = (plant.axes(), plant.input_unit());
    writeln!(
        out,
        "t_s,period,r_{a}_rad,r_{b}_rad,rdot_{a}_rad_s,rdot_{b}_rad_s,meas_{a}_rad,meas_{b}_rad,\
         u_{a}_{u},u_{b}_{u},state,faults"
    )
}

/// One row of the telemetry CSV (shortest round-trip decimals of the values as the board sent
/// them; `meas_` is the angle as the board measured it, `faults` the flag names joined by
/// `|`).
pub fn write_csv_row(row: &Telemetry, mut out: impl Write) -> std::io::Result<()> {
    let [(r0, rd0), (r1, rd1)] = row.reference.map(|(r, rd)| (f64::from(r), f64::from(rd)));
    let [m0, m1] = row.answer.angle.map(f64::from);
    let [u0, u1] = row.answer.u.map(f64::from);
    writeln!(
        out,
        "{},{},{r0},{r1},{rd0},{rd1},{m0},{m1},{u0},{u1},{},{}",
        row.t,
        row.period,
        state_name(row.state()),
        flag_names(row.answer.faults)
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
    s += &format!(
        "\nafter Disarm the board is {} (motors off); Stop sent",
        state_name(run.disarmed.state)
    );
    s
}
