//! `twinrotor-sim`: the command-line simulator.
//!
//! With no arguments it runs the default scenario (Taskin case 1 on the TRMS) and prints a
//! metrics table. A command-line mistake (unknown option, missing or invalid value) prints
//! clap's full message with the usage and the valid values; every other error is one line on
//! stderr. Both exit with a non-zero status.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use twinrotor_sim::cli::{self, CliError};
use twinrotor_sim::controllers::{ControllerId, ControllerPlant as _};
use twinrotor_sim::plot::{PlotRecorder, plot_run};
use twinrotor_sim::rig::RigArg;
use twinrotor_sim::run::{RunOptions, run_with_faults};
use twinrotor_sim::scenario::{self, PlantKind};
use twinrotor_sim::sim::CsvWriter;
use twinrotor_sim::tuning::TunedParams;

#[derive(Parser, Debug)]
#[command(
    name = "twinrotor-sim",
    version,
    about = "Twin-rotor controller simulator"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run one closed-loop scenario and print its metrics.
    Run(RunArgs),
    /// List the built-in scenarios.
    Scenarios,
    /// Evaluate the Taskin fuzzy inference system on a CSV of normalised inputs.
    FisEval(cli::fis_eval::Args),
    /// Offline design: LQR / integral LQR / observer gains.
    Design(cli::design::Args),
    /// Write tuned parameters into a rig file (what the firmware build reads).
    Export(cli::export::Args),
    /// Tune controller parameters with particle swarm optimisation.
    Tune(cli::tune::Args),
    /// Robustness sweep: one controller on many plants with randomly perturbed parameters.
    ///
    /// Every physical parameter of the plant is drawn independently and uniformly from
    /// nominal x [1 - spread, 1 + spread]; the samples run in parallel. A sample is diverged
    /// if an angle became non-finite or left the rig's plausible range, settled if every axis
    /// that takes a step ends inside its 5 % band and stays there, unsettled otherwise. The
    /// output gives the counts, min/median/max of rise time, overshoot and 5 % settling time
    /// per axis, and the worst plants: the highest settling time + overshoot cost (the tuning
    /// cost st+ov; diverged plants first), with each parameter's factor. The scenario must
    /// hold a step.
    Robust(cli::robust::Args),
    /// Regenerate both papers' tables and figures next to the papers' numbers.
    Reproduce(cli::reproduce::Args),
    /// Processor in the loop: the firmware in QEMU against the host plant.
    Pil(cli::pil::Args),
    /// Hardware in the loop: a real board on a serial port against the host plant.
    Hil(cli::hil::Args),
    /// A board driving a real rig: stream a scenario's references to it and record its
    /// telemetry.
    ///
    /// For the NUCLEO's rig build (`--features stm32f4,<controller>`): its TIM5 loop reads
    /// the encoders and drives the motors; this command checks its Hello, arms it as `hil`
    /// does, sends one reference per control period on the host's clock and records every
    /// answer (measured angles, commands, arming state, fault flags) to CSV and plot. The end
    /// of the scenario, Ctrl-C or an error sends Disarm and Stop (motors off). Only the
    /// scenario's references reach the board: its disturbances are not applied (the rig is
    /// real). It arms only `--rig FILE` whose `board check` passed (FILE.check), unless
    /// `--unchecked`; `board check` is the bring-up check itself.
    Board(cli::board::Args),
    /// A simulated board in rig mode on a pseudo-terminal, for `board` without hardware.
    ///
    /// Prints the device path, then serves one session: the firmware runtime with the rig
    /// file's controller and plant model, one control period per measurement. With
    /// `--true-rig` the simulated rig is another rig file's (its physics, encoders and motor
    /// wiring): a rig that differs from what the firmware was built for.
    SimBoard(cli::sim_board::Args),
    /// Fit a rig file's [plant] parameters and motor lags to a logged experiment (nonlinear
    /// least squares), or exit non-zero naming why the fit is not an identification.
    ///
    /// The logged commands are played through the plant model; Levenberg-Marquardt fits the
    /// chosen parameters (physical ones as factors of their start values, so parameters of any
    /// magnitude are alike; motor lags in s) first on 1 s segments from the measured states
    /// (multiple shooting), then over the whole log from rest with the two initial angles, so
    /// that the model's angles match the measured ones. Prints each fitted value with its standard
    /// error (from the Jacobian at the optimum), the normalised RMS error per axis before and
    /// after, and writes the start rig with the fitted values. Record a log with an excitation
    /// scenario: `run --scenario trms-prbs --controller lqr --csv LOG.csv` (docs/identification.md).
    Identify(cli::identify::Args),
}

#[derive(Args, Debug, Default)]
#[command(allow_negative_numbers = true)]
struct RunArgs {
    /// Plant model (default: the rig file's, the scenario's or the controller's, else trms).
    #[arg(long, value_enum)]
    plant: Option<PlantKind>,
    /// Controller (default per plant: fuzzy on the trms, dilqr on the tras).
    #[arg(long, value_enum)]
    controller: Option<ControllerId>,
    /// The scenario, the run length, the outputs and the number format: the options of `pil`
    /// and `hil` (`--sensor encoder` equals them).
    #[command(flatten)]
    run: cli::shared::LockstepArgs,
    /// Control period, s (default: 0.001 trms, 0.01 tras; at most 0.05 trms, 0.08 tras).
    #[arg(long)]
    dt: Option<f64>,
    /// RK4 steps per control period (at most 1000).
    #[arg(long, default_value_t = 1)]
    substeps: u32,
    /// Standard deviation of the angle measurement noise, rad (at most 1).
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// Seed of the measurement noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Report the measured angles as the rig's quadrature counters do: the count's edge below
    /// the angle in the counting direction, counted from [encoder] rest_angle
    /// (docs/identification.md §Sensor model).
    #[arg(long)]
    quantise: bool,
    /// What the controller measures: `ideal`, the plant's true angles and rates (the papers'
    /// set-up, for reproducing them and comparing designs); `encoder`, encoder counts through
    /// the firmware runtime (16-bit counters, its rate filter, its control loop), the same
    /// code and numbers as `pil` and `hil`: use it to predict the firmware on the rig.
    #[arg(long, value_enum, default_value_t)]
    sensor: cli::encoder::SensorModel,
    /// TRAS only: the paper's decoupled model (cross-coupling terms off).
    #[arg(long)]
    decoupled: bool,
    /// Run the controller of a tuned-parameter file (written by `tune --out`).
    #[arg(long)]
    params: Option<PathBuf>,
    /// Inject a fault (repeatable; T in s, AXIS 0 or 1): glitch:T:AXIS:VALUE (the measured
    /// angle reads VALUE, also nan/inf/-inf, for the one period at T), stuck:T:AXIS (frozen
    /// from T), dropout:T:D (angles and rates read NaN for D s), bias:T:AXIS:VALUE (VALUE rad
    /// added from T), thrust:T:AXIS:GAIN (that rotor's thrust x GAIN, 0 to 2, from T). The JSON
    /// gets a `faults` array (time, kind, the controller's reaction at the fault's first
    /// period, its periods and how many were rejected) and per axis `recovery_time`: s from the
    /// end of the last fault (the onset of a stuck/bias/thrust fault) until the angle is back
    /// for good within 5 % of the axis' reference scale of the same run without faults, null
    /// if never. At most 100 faults.
    #[arg(long = "inject", value_name = "SPEC")]
    inject: Vec<String>,
    #[command(flatten)]
    rig: RigArg,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help / --version
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // Usage errors in full: which argument is missing, the usage line, valid values.
            let _ = e.print();
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
        }
    };
    let result = match cli.command {
        None => run_command(&RunArgs {
            substeps: 1,
            ..RunArgs::default()
        }),
        Some(Command::Run(args)) => run_command(&args),
        Some(Command::Scenarios) => {
            for s in scenario::all() {
                twinrotor_sim::outln!("{:<26} {:<5} {}", s.name, s.plant.name(), s.description);
            }
            Ok(())
        }
        Some(Command::FisEval(args)) => cli::fis_eval::execute(&args),
        Some(Command::Design(args)) => cli::design::execute(&args),
        Some(Command::Tune(args)) => cli::tune::execute(&args),
        Some(Command::Robust(args)) => cli::robust::execute(&args),
        Some(Command::Reproduce(args)) => cli::reproduce::execute(&args),
        Some(Command::Pil(args)) => cli::pil::execute(&args),
        Some(Command::Hil(args)) => cli::hil::execute(&args),
        Some(Command::Board(args)) => cli::board::execute(&args),
        Some(Command::SimBoard(args)) => cli::sim_board::execute(&args),
        Some(Command::Export(args)) => cli::export::execute(&args),
        Some(Command::Identify(args)) => cli::identify::execute(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e.to_string()),
    }
}

fn fail(msg: &str) -> ExitCode {
    let msg = msg.strip_prefix("error: ").unwrap_or(msg);
    eprintln!("error: {msg}");
    ExitCode::FAILURE
}

/// The plant of a `run`: `--plant` if given, else the rig file's, else the one that the
/// scenario or the controller (or the tuned-parameter file) is for, else the TRMS. A `--plant` that contradicts them is
/// left for [`run`] to reject with its one-line reason.
fn resolve_plant(args: &RunArgs) -> Result<PlantKind, CliError> {
    if let Some(plant) = args.plant {
        return Ok(plant);
    }
    if let Some(kind) = args.rig.kind()? {
        return Ok(kind);
    }
    if let Some(name) = args.run.scenario.name() {
        return Ok(scenario::find(name)?.plant);
    }
    if let Some(path) = args.run.scenario.file() {
        return Ok(twinrotor_sim::scenario_file::load(path)?.plant);
    }
    if let Some(controller) = args.controller {
        return Ok(controller.plant());
    }
    if let Some(path) = &args.params {
        let text = TunedParams::read_text(path)?;
        return Ok(TunedParams::from_json(&text)?.controller.plant());
    }
    Ok(PlantKind::Trms)
}

/// The `run` options of an encoder run; those it cannot honour are listed for its error.
fn encoder_run(args: &RunArgs, plant: PlantKind) -> cli::encoder::EncoderRun {
    let given = [
        ("dt", args.dt.is_some()),
        ("substeps", args.substeps != 1),
        ("noise", args.noise != 0.0),
        ("seed", args.seed != 0),
        ("quantise", args.quantise),
        ("decoupled", args.decoupled),
        ("params", args.params.is_some()),
        ("inject", !args.inject.is_empty()),
    ];
    cli::encoder::EncoderRun {
        plant,
        controller: args.controller,
        run: args.run.clone(),
        fixed_by_runtime: given.iter().filter(|(_, g)| *g).map(|(f, _)| *f).collect(),
        rig: args.rig.rig.clone(),
    }
}

fn run_command(args: &RunArgs) -> Result<(), CliError> {
    let plant = resolve_plant(args)?;
    if args.sensor == cli::encoder::SensorModel::Encoder {
        return cli::encoder::execute(&encoder_run(args, plant));
    }
    if !args.run.set.is_empty() || args.run.view.any() {
        return Err(CliError::from(
            "--set, --live and --udp act on the firmware runtime's session: add --sensor encoder",
        ));
    }
    let options = RunOptions {
        plant,
        controller: args.controller,
        scenario: args.run.scenario.scenario.name.clone(),
        scenario_file: args.run.scenario.scenario.file.clone(),
        dt: args.dt,
        duration: args.run.scenario.duration,
        substeps: args.substeps,
        noise_std: args.noise,
        seed: args.seed,
        quantise: args.quantise,
        decoupled: args.decoupled,
        params: args.params.clone(),
        faults: args
            .inject
            .iter()
            .map(|spec| spec.parse())
            .collect::<Result<_, _>>()?,
        rig: Some(args.rig.load(plant)?),
        arith: args.run.format.arith,
        start: args.run.scenario.start,
    };
    // Open the CSV file before the run, so a bad path fails fast; rows stream to it.
    let mut csv = match &args.run.csv {
        Some(path) => {
            let file = std::fs::File::create(path)
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            Some(
                CsvWriter::new(std::io::BufWriter::new(file), plant)
                    .map_err(|e| format!("writing the CSV failed: {e}"))?,
            )
        }
        None => None,
    };
    let mut plot = match &args.run.plot {
        Some(path) => {
            std::fs::File::create(path)
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            Some(PlotRecorder::new())
        }
        None => None,
    };
    let (report, faults) = run_with_faults(&options, &mut (&mut csv, &mut plot))?;
    if let Some(csv) = csv {
        csv.finish()
            .map_err(|e| format!("writing the CSV failed: {e}"))?;
    }
    if let (Some(path), Some(recorder)) = (&args.run.plot, &plot) {
        let mut title = format!(
            "{} on the {} with {}",
            report.scenario,
            plant.name(),
            report.controller
        );
        if recorder.every() > 1 {
            title += &format!(" (every {}th period drawn)", recorder.every());
        }
        plot_run(path, plant, &recorder.trajectory, &title)?;
    }
    if args.run.json {
        let mut json = report.to_json();
        if let Some(f) = &faults {
            f.add_to_json(&mut json, plant.axes());
        }
        twinrotor_sim::outln!("{json}");
    } else {
        twinrotor_sim::out!("{}", report.table());
        if let Some(f) = &faults {
            twinrotor_sim::out!("{}", f.table(plant.axes()));
        }
    }
    Ok(())
}
