//! `twinrotor-sim pil`: processor in the loop, the firmware in QEMU against the host plant.

use crate::cli::CliError;
use std::path::PathBuf;
use std::time::Duration;

use crate::batch::{BatchSender, Closed};
use crate::controllers::{ControllerId, ControllerPlant as _};
use crate::pil::firmware::{Board, FirmwareWorkspace};
use crate::pil::lockstep::{Answer, Comparison};
use crate::pil::{HostRuntime, Plan, QemuConfig, QemuTransport, summary_of};
use crate::tick::SinkError;

/// The host's prediction of `plan` (the firmware runtime on the host), its answers sent to
/// `to`. A closed channel (the firmware run ended with an error) ends it quietly.
fn predict(plan: &Plan, mut to: BatchSender<Answer>) -> Result<(), CliError> {
    let mut host = HostRuntime::for_rig_arith(plan.controller, plan.arith, &plan.rig)?;
    let mut closed = false;
    let mut silent = crate::pil::console::Silent;
    let result = plan.run_into(&mut host, &mut silent, &mut |_| {}, &mut |_, answer| {
        to.push(*answer).map_err(|Closed| {
            closed = true;
            SinkError::Stopped("the firmware run stopped")
        })
    });
    if closed {
        return Ok(());
    }
    result?;
    // The receiver may be gone already (the firmware run ended with an error).
    let _ = to.finish();
    Ok(())
}

/// Arguments of `pil`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Controller; the firmware is built with it.
    #[arg(long, value_enum)]
    pub controller: ControllerId,
    /// The scenario, the run length, the outputs and the number format.
    #[command(flatten)]
    pub run: super::shared::LockstepArgs,
    /// The emulated board: `mps2-an386` (Cortex-M4F) or `mps2-an385` (Cortex-M3, no FPU: the
    /// firmware is built for thumbv7m-none-eabi). Both have the same UART and memory map.
    #[arg(long, value_enum, default_value_t)]
    pub board: Board,
    /// Firmware ELF built for the qemu board (default: build firmware-example with cargo, the
    /// command `pil` prints).
    #[arg(long, conflicts_with = "firmware_dir")]
    pub firmware: Option<PathBuf>,
    /// The firmware's directory (`firmware-example/`) to build from (default:
    /// `$TWINROTOR_FIRMWARE_DIR`, else the first `firmware-example/` from the current directory
    /// upward). Cargo's target directory is its own: `CARGO_TARGET_DIR` when set.
    #[arg(long, value_name = "DIR")]
    pub firmware_dir: Option<PathBuf>,
    /// QEMU executable.
    #[arg(long, default_value = "qemu-system-arm")]
    pub qemu: PathBuf,
    /// Bound on each command frame, ms.
    #[arg(long, default_value_t = 2000)]
    pub timeout_ms: u64,
    /// Also run the firmware runtime on the host (`run --sensor encoder`) and fail unless
    /// every command is bit-identical.
    #[arg(long)]
    pub check: bool,
    /// No progress bar and no summary line on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// The firmware's link: `pipes` (whole frames through semihosting, the default) or `uart`
    /// (the emulated UART on loopback TCP, a board's byte stream: ~100x slower).
    #[arg(long, value_enum, default_value_t)]
    pub transport: QemuTransport,
    /// Leave QEMU and the lockstep thread to the scheduler instead of one CPU (slower; for
    /// comparison).
    #[arg(long)]
    pub no_pin: bool,
    /// The rig (`--rig FILE`): the firmware is built from it (`TWINROTOR_RIG`) and the host
    /// plant simulates it.
    #[command(flatten)]
    pub rig: crate::rig::RigArg,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let kind = args.controller;
    let rig = args.rig.load(kind.plant())?;
    let plan = args.run.plan(kind, rig)?;
    let mut qemu = QemuConfig {
        program: args.qemu.clone(),
        transport: args.transport,
        pin_cpu: !args.no_pin,
        board: args.board,
        ..QemuConfig::default()
    };
    qemu.timeouts.frame = Duration::from_millis(args.timeout_ms.max(1));
    let mut outputs = super::outputs::Outputs::create(
        args.run.csv.as_deref(),
        args.run.plot.as_deref(),
        kind.plant(),
    )?;
    // From `--rig FILE` the firmware is built from that file itself: the command
    // `docs/your-own-rig.md` step 6 documents (`TWINROTOR_RIG=FILE cargo build … --features
    // qemu,<controller>,rig-file`), as `build-all.sh` builds the test suite's rigs; without it,
    // from the paper's rig.
    let firmware = match &args.firmware {
        Some(elf) => {
            if !args.quiet {
                eprintln!("pil: firmware {} (given by --firmware)", elf.display());
            }
            elf.clone()
        }
        None => {
            let workspace = FirmwareWorkspace::find(args.firmware_dir.as_deref())?;
            // Fail on a missing QEMU before a minute of firmware build.
            crate::pil::qemu::probe(&qemu.program)?;
            let arith = args.run.format.arith;
            let built = match &args.rig.rig {
                Some(file) => workspace.build_qemu_from(kind, arith, args.board, file)?,
                None => workspace.build_qemu_for(kind, arith, args.board, &plan.rig)?,
            };
            if !args.quiet {
                eprintln!("pil: firmware {built}");
            }
            built.elf
        }
    };
    if args.check && args.run.view.live {
        return Err(
            "--check predicts the whole run as planned; the live view's changes and early stop \
             cannot be predicted: drop --live (or --check; --set and --udp work with --check)"
                .into(),
        );
    }
    let mut live = args.run.live(&plan)?;
    let bar = super::outputs::progress_bar(plan.config.ticks(), args.quiet || live.owns_terminal());
    // With --check the host's prediction runs alongside on another thread (started before
    // this one pins itself next to QEMU) and its answers arrive in batches over a bounded
    // channel: each firmware answer is compared as it comes (constant memory).
    let scoped = std::thread::scope(|scope| {
        let (to_compare, mut prediction) = crate::batch::channel::<Answer>();
        let host = args.check.then(|| {
            let plan = &plan;
            scope.spawn(move || predict(plan, to_compare))
        });
        let mut comparison = Comparison::default();
        let mut consoles = crate::pil::console::Consoles::new();
        live.join(&mut consoles);
        let result = plan.run_qemu_into(
            Some(firmware),
            &qemu,
            &mut consoles,
            &mut |done| bar.set_position(done as u64),
            &mut |tick, answer| {
                if args.check {
                    comparison.add(Some(*answer), prediction.next());
                }
                outputs.record(tick)
            },
        );
        bar.finish_and_clear();
        drop(consoles);
        live.finish("pil");
        let (report, run) = result?;
        if let Some(host) = host {
            // Predicted periods beyond the firmware's.
            for want in prediction {
                comparison.add(None, Some(want));
            }
            host.join()
                .map_err(|_| "the host's prediction panicked".to_string())??;
        }
        Ok::<_, CliError>((report, run, comparison))
    });
    // An error keeps what was recorded: the CSV and the plot of the periods run.
    let (report, run, comparison) = match scoped {
        Ok(done) => done,
        Err(e) => {
            let name =
                crate::controllers::ArithmeticLabel::label(plan.arith, plan.controller.name());
            return Err(outputs.keep(plan.scenario.name, &name, e));
        }
    };
    if !args.quiet {
        // The firmware armed: its checksum of the rig constants equals the host's of the rig
        // file, which a board built from the same file must also give `hil` or `board`.
        let checksum = crate::pil::config_checksum(kind, args.run.format.arith, &plan.rig)?;
        eprintln!("pil: armed with configuration checksum {checksum:#010x}");
        if run.timing.exchanges < plan.config.ticks() {
            eprintln!(
                "pil: stopped from the live view after {} periods",
                crate::pil::thousands(run.timing.exchanges)
            );
        }
        eprintln!("pil: {}", summary_of(&run.timing, &run.faults));
    }
    if args.check {
        comparison
            .first_difference()
            .map_or(Ok(()), |(k, got, want)| {
                Err(CliError::from(format!(
                    "PIL differs from the firmware runtime on the host at period {k}: firmware \
                 {got:?}, host {want:?}"
                )))
            })?;
        if !args.quiet {
            eprintln!(
                "pil: all {} commands bit-identical to the firmware runtime on the host",
                comparison.compared()
            );
        }
    }
    outputs.finish(&report, args.run.json)
}
