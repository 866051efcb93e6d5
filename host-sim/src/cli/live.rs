//! The options of the live view and the telemetry stream (`board`, `pil`, `hil`,
//! `run --sensor encoder`), and starting and ending them around a run.

use std::net::SocketAddr;
use std::num::NonZeroUsize;

use crate::cli::CliError;
use crate::controllers::ControllerId;
use crate::live::{LiveTerminal, LiveView, TelemetryStream};
use crate::pil::console::Consoles;
use crate::pil::params::BoardParam;
use crate::scenario::PlantKind;

/// The seconds of telemetry the live view draws.
const LIVE_WINDOW_S: f64 = 10.0;

/// `--live`, `--udp`, `--udp-every`.
#[derive(clap::Args, Clone, Debug, Default, PartialEq)]
pub struct LiveArgs {
    /// The live view in this terminal while the run goes: per axis the angle against its
    /// reference and the command, the arming state, the fault flags and the parameter table,
    /// with keys to arm, disarm, stop and change a parameter (docs/live-view.md). Replaces the
    /// progress bar; the summary follows on stdout.
    #[arg(long)]
    pub live: bool,
    /// Also send each period as one JSON datagram over UDP to ADDR (default 127.0.0.1:9870;
    /// PlotJuggler's "UDP Server" with the JSON protocol opens it, docs/live-view.md). Output
    /// only: nothing arrives by it.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:9870")]
    pub udp: Option<SocketAddr>,
    /// Send every Nth period over `--udp` only.
    #[arg(long, value_name = "N")]
    pub udp_every: Option<NonZeroUsize>,
}

/// The live view and the telemetry stream of one run, as asked for.
pub struct Live {
    terminal: Option<LiveTerminal>,
    stream: Option<TelemetryStream>,
}

impl LiveArgs {
    /// Whether anything was asked for.
    pub fn any(&self) -> bool {
        self.live || self.udp.is_some()
    }

    /// Start what was asked for, for a run of `kind` on `plant` whose board has `table`.
    pub fn start(
        &self,
        plant: PlantKind,
        kind: ControllerId,
        table: Vec<BoardParam>,
    ) -> Result<Live, CliError> {
        let every = self.udp_every.unwrap_or(NonZeroUsize::MIN);
        let stream = self
            .udp
            .map(|addr| TelemetryStream::new(plant, addr).map(|s| s.every(every)))
            .transpose()
            .map_err(|e| format!("--udp: cannot open a UDP socket: {e}"))?;
        let terminal = if self.live {
            let mut view = LiveView::new(plant, kind, table, LIVE_WINDOW_S);
            if let Some(stream) = &stream {
                view = view.with_note(format!("udp → {}", stream.target()));
            }
            Some(
                LiveTerminal::start(view)
                    .map_err(|e| format!("--live: {e}; without a terminal, use --udp"))?,
            )
        } else {
            None
        };
        Ok(Live { terminal, stream })
    }
}

impl Live {
    /// The live view owns the terminal (no progress bar or status lines under it).
    pub fn owns_terminal(&self) -> bool {
        self.terminal.is_some()
    }

    /// Add the view and the stream to `consoles`.
    pub fn join<'a>(&'a mut self, consoles: &mut Consoles<'a>) {
        if let Some(terminal) = self.terminal.as_mut() {
            consoles.push(terminal);
        }
        if let Some(stream) = self.stream.as_mut() {
            consoles.push(stream);
        }
    }

    /// Give the terminal back; then report the view's failure and the stream's datagrams on
    /// stderr (`who`: the command).
    pub fn finish(self, who: &str) {
        if let Some((_, Err(e))) = self.terminal.map(LiveTerminal::finish) {
            eprintln!("{who}: the live view failed: {e}");
        }
        if let Some(stream) = &self.stream {
            eprintln!(
                "{who}: {} datagrams sent to {} over UDP ({} dropped)",
                crate::pil::thousands(stream.sent() as usize),
                stream.target(),
                crate::pil::thousands(stream.dropped() as usize)
            );
        }
    }
}
