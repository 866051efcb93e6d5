//! The telemetry as UDP JSON datagrams, one per answered period, for PlotJuggler (its "UDP
//! Server" source with the JSON protocol) or anything that reads JSON from a socket.
//!
//! ```json
//! {"t":1.234,"period":1234,"state":"armed","armed":true,"faults":"SATURATED","fault_bits":2,
//!  "flag":{"INPUT":false,"SATURATED":true,…,"CHECK":false},
//!  "pitch":{"ref":0.1,"ref_rate":0,"angle":0.0952,"error":0.0048,"u":1.25},
//!  "yaw":{"ref":…,"ref_rate":…,"angle":…,"error":…,"u":…}}
//! ```
//!
//! (one line; the axis keys are the plant's: `pitch`/`yaw` on the TRMS, `horizontal`/
//! `vertical` on the TRAS). `t` is the scenario time in seconds (PlotJuggler's "use field as
//! timestamp" with field name `t`); an unread angle (NaN) is `null`, which PlotJuggler skips.
//!
//! The stream is output only: the socket never reads, so nothing on the network can arm the
//! board or change a parameter through it. It binds to the loopback address unless the user
//! names a destination elsewhere, and never blocks: a datagram the kernel cannot take at once
//! is dropped and counted.

use std::fmt::Write as _;
use std::io;
use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, UdpSocket};
use std::num::NonZeroUsize;

use twinrotor_link::Faults;

use crate::pil::console::{Console, Request};
use crate::pil::exchange::flag_names;
use crate::pil::exchange::state_name;
use crate::pil::stream::Telemetry;
use crate::scenario::PlantKind;
use twinrotor_link::ArmState;

/// PlotJuggler's default UDP Server port.
pub const DEFAULT_PORT: u16 = 9870;

/// Where the stream goes unless told: `127.0.0.1:9870`.
pub fn default_target() -> SocketAddr {
    SocketAddr::from((Ipv4Addr::LOCALHOST, DEFAULT_PORT))
}

/// The address the sending socket binds to for `target`: the loopback address (port chosen by
/// the system) for a loopback target; for a target the user named elsewhere, every interface
/// of its family (the only way to reach it; the socket still never reads).
pub fn bind_address_for(target: SocketAddr) -> SocketAddr {
    match target {
        SocketAddr::V4(t) if t.ip().is_loopback() => (Ipv4Addr::LOCALHOST, 0).into(),
        SocketAddr::V6(t) if t.ip().is_loopback() => (Ipv6Addr::LOCALHOST, 0).into(),
        SocketAddr::V4(_) => (Ipv4Addr::UNSPECIFIED, 0).into(),
        SocketAddr::V6(_) => (Ipv6Addr::UNSPECIFIED, 0).into(),
    }
}

/// One UDP JSON datagram per answered period (or every `n`th, [`every`](Self::every)).
#[derive(Debug)]
pub struct TelemetryStream {
    socket: UdpSocket,
    target: SocketAddr,
    axes: [&'static str; 2],
    every: usize,
    sent: u64,
    dropped: u64,
    last_error: Option<io::ErrorKind>,
    buf: String,
}

impl TelemetryStream {
    /// A stream of `plant`'s telemetry to `target`, from a socket bound as
    /// [`bind_address_for`] says.
    pub fn new(plant: PlantKind, target: SocketAddr) -> io::Result<Self> {
        Self::with_bind(plant, target, bind_address_for(target))
    }

    /// A stream to `target` from a socket bound to `bind` (a user-named address).
    pub fn with_bind(plant: PlantKind, target: SocketAddr, bind: SocketAddr) -> io::Result<Self> {
        let socket = UdpSocket::bind(bind)?;
        socket.set_nonblocking(true)?;
        Ok(Self {
            socket,
            target,
            axes: plant.axes(),
            every: 1,
            sent: 0,
            dropped: 0,
            last_error: None,
            buf: String::with_capacity(512),
        })
    }

    /// Send only every `n`th period (period index a multiple of `n`): `n` = 10 turns a 1 kHz
    /// loop into a 100 Hz stream.
    pub fn every(mut self, n: NonZeroUsize) -> Self {
        self.every = n.get();
        self
    }

    /// The sending socket's address.
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Where the datagrams go.
    pub fn target(&self) -> SocketAddr {
        self.target
    }

    /// Datagrams sent.
    pub fn sent(&self) -> u64 {
        self.sent
    }

    /// Datagrams the system did not take (full buffer, unreachable destination).
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// The kind of the last send error, if any.
    pub fn last_error(&self) -> Option<io::ErrorKind> {
        self.last_error
    }

    /// Send `row` (unless [`every`](Self::every) skips its period); `Ok(false)` if skipped.
    /// Never blocks; an error is also counted in [`dropped`](Self::dropped).
    pub fn send(&mut self, row: &Telemetry) -> io::Result<bool> {
        if !row.period.is_multiple_of(self.every) {
            return Ok(false);
        }
        self.buf.clear();
        write_datagram(&mut self.buf, self.axes, row);
        match self.socket.send_to(self.buf.as_bytes(), self.target) {
            Ok(_) => {
                self.sent += 1;
                Ok(true)
            }
            Err(e) => {
                self.dropped += 1;
                self.last_error = Some(e.kind());
                Err(e)
            }
        }
    }
}

impl Console for TelemetryStream {
    /// Never asks anything: the stream is output only.
    fn next_request(&mut self, _period: usize) -> Option<Request> {
        None
    }

    /// Sends the row; an error is counted, not fatal to the run.
    fn telemetry(&mut self, row: &Telemetry) {
        let _ = self.send(row);
    }
}

/// The datagram of `row` for a plant with `axes`, as [`TelemetryStream`] sends it.
pub fn datagram(axes: [&str; 2], row: &Telemetry) -> String {
    let mut out = String::with_capacity(512);
    write_datagram(&mut out, axes, row);
    out
}

/// A JSON number (the shortest text that reads back as `v`), or `null` for NaN and
/// infinities (JSON has neither).
fn number(out: &mut String, v: f64) {
    if v.is_finite() {
        let _ = write!(out, "{v}");
    } else {
        out.push_str("null");
    }
}

/// [`number`] of an `f32`, in its own shortest text (`0.1`, not `0.10000000149011612`).
fn number32(out: &mut String, v: f32) {
    if v.is_finite() {
        let _ = write!(out, "{v}");
    } else {
        out.push_str("null");
    }
}

fn write_datagram(out: &mut String, axes: [&str; 2], row: &Telemetry) {
    let faults = row.answer.faults;
    let state = row.state();
    out.push_str("{\"t\":");
    number(out, row.t);
    let _ = write!(
        out,
        ",\"period\":{},\"config_checksum\":{},\"state\":\"{}\",\"armed\":{},\"faults\":\"{}\",\"fault_bits\":{},\"flag\":{{",
        row.period,
        row.checksum,
        state_name(state),
        state == ArmState::Armed,
        flag_names(faults),
        faults.bits()
    );
    for (k, (flag, name)) in Faults::NAMED.iter().enumerate() {
        let sep = if k == 0 { "" } else { "," };
        let _ = write!(out, "{sep}\"{name}\":{}", faults.contains(*flag));
    }
    out.push('}');
    for (i, axis) in axes.iter().enumerate() {
        let (reference, rate) = row.reference[i];
        let angle = row.answer.angle[i];
        let _ = write!(out, ",\"{axis}\":{{\"ref\":");
        number32(out, reference);
        out.push_str(",\"ref_rate\":");
        number32(out, rate);
        out.push_str(",\"angle\":");
        number32(out, angle);
        out.push_str(",\"error\":");
        number32(out, reference - angle);
        out.push_str(",\"u\":");
        number32(out, row.answer.u[i]);
        out.push('}');
    }
    out.push('}');
}
