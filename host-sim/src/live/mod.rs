//! The live side of a board run (`twinrotor-sim board`): what a person at the terminal sees
//! and does while the references stream, and the telemetry as a stream for other tools.
//!
//! ```text
//! streaming loop ──next_request/telemetry/notice──▶ Tee((LiveTerminal, TelemetryStream), Schedule)
//!                                                    │               │
//!      UI thread: keys (poll), redraw every 100 ms ◀─┘               └─▶ UDP JSON datagrams
//!      (LiveView behind a mutex; the loop never writes to the terminal)   to 127.0.0.1:9870
//! ```
//!
//! * [`LiveView`]: the state of the view (a bounded, decimated window of recent periods, the
//!   arming state, faults, the board's last notice, the parameter table and the key handling)
//!   and its drawing with ratatui; no I/O, so it is tested with ratatui's `TestBackend`.
//! * [`LiveTerminal`]: the view in the terminal (crossterm on stderr), drawn and fed keys by
//!   its own thread; it implements [`Console`](crate::pil::console::Console) by locking the view
//!   for a few microseconds per call.
//! * [`TelemetryStream`]: one UDP JSON datagram per answered period, output only (PlotJuggler's
//!   "UDP Server" with the JSON protocol plots it as sent).
//! * [`Tee`] and [`Consoles`]: several consoles on one run (requests from each in turn,
//!   telemetry and notices to all).

mod draw;
mod terminal;
mod udp;
mod view;

#[cfg(test)]
mod tests;

pub use crate::pil::console::{Consoles, Tee};
pub use terminal::{LiveTerminal, POLL_EVERY, REDRAW_EVERY};
pub use udp::{DEFAULT_PORT, TelemetryStream, bind_address_for, datagram, default_target};
pub use view::{Level, LiveView, MAX_POINTS, Point, Shown, format_value};
