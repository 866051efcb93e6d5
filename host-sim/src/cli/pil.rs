//! `twinrotor-sim pil`: processor in the loop, the firmware in QEMU against the host plant.

use crate::cli::CliError;
use std::path::PathBuf;
use std::time::Duration;

use crate::batch::{BatchSender, Closed};
use crate::controllers::ControllerKind;
use crate::pil::firmware::Board;
use crate::pil::lockstep::{Answer, Comparison};
use crate::pil::{HostRuntime, Plan, QemuConfig, QemuTransport, summary_of};
use crate::tick::SinkError;

/// The host's prediction of `plan` (the firmware runtime on the host), its answers sent to
/// `to`. A closed channel (the firmware run ended with an error) ends it quietly.
fn predict(plan: &Plan, mut to: BatchSender<Answer>) -> Result<(), CliError> {
    let mut host = HostRuntime::for_rig_arith(plan.controller, plan.arith, &plan.rig)?;
    let mut closed = false;
    let result = plan.run_into(&mut host, &mut |_| {}, &mut |_, answer| {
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

/// `--transport` of `pil`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Transport {
    /// Semihosting pipes.
    #[default]
    Pipes,
    /// UART0 on loopback TCP.
    Uart,
}

/// Arguments of `pil`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Controller: fuzzy, lqr (TRMS); dilqr, ccpid (TRAS). The firmware is built with it.
    #[arg(long)]
    pub controller: String,
    /// The scenario, the run length, the outputs and the number format.
    #[command(flatten)]
    pub run: super::shared::LockstepArgs,
    /// The emulated board: `mps2-an386` (Cortex-M4F) or `mps2-an385` (Cortex-M3, no FPU: the
    /// firmware is built for thumbv7m-none-eabi). Both have the same UART and memory map.
    #[arg(long, value_enum, default_value_t)]
    pub board: Board,
    /// Firmware ELF built for the qemu board (default: build firmware-example with cargo).
    #[arg(long)]
    pub firmware: Option<PathBuf>,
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
    pub transport: Transport,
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
    let kind: ControllerKind = args.controller.parse()?;
    let rig = args.rig.load(kind.plant())?;
    let plan = args.run.plan(kind, rig)?;
    let mut qemu = QemuConfig {
        program: args.qemu.clone(),
        transport: match args.transport {
            Transport::Pipes => QemuTransport::Pipes,
            Transport::Uart => QemuTransport::Uart,
        },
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
    let bar = super::outputs::progress_bar(plan.config.ticks(), args.quiet);
    // From `--rig FILE` the firmware is built from that file itself (as `TWINROTOR_RIG=FILE
    // cargo build` builds it, and `build-all.sh` for the test suite's rigs).
    let firmware = match (&args.firmware, &args.rig.rig) {
        (Some(elf), _) => Some(elf.clone()),
        (None, Some(file)) => {
            crate::pil::qemu::probe(&qemu.program)?;
            Some(crate::pil::firmware::build_qemu_firmware_from(
                kind,
                args.run.arith,
                args.board,
                file,
            )?)
        }
        (None, None) => None,
    };
    // With --check the host's prediction runs alongside on another thread (started before
    // this one pins itself next to QEMU) and its answers arrive in batches over a bounded
    // channel: each firmware answer is compared as it comes (constant memory).
    let (report, run, comparison) = std::thread::scope(|scope| {
        let (to_compare, mut prediction) = crate::batch::channel::<Answer>();
        let host = args.check.then(|| {
            let plan = &plan;
            scope.spawn(move || predict(plan, to_compare))
        });
        let mut comparison = Comparison::default();
        let result = plan.run_qemu_into(
            firmware,
            &qemu,
            &mut |done| bar.set_position(done as u64),
            &mut |tick, answer| {
                if args.check {
                    comparison.add(Some(*answer), prediction.next());
                }
                outputs.record(tick)
            },
        );
        bar.finish_and_clear();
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
    })?;
    if !args.quiet {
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
