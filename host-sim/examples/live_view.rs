//! The live view and the UDP stream on a stand-in board, without hardware:
//!
//! ```text
//! cargo run -p twinrotor-sim --example live_view [SECONDS] [UDP_TARGET]
//! ```
//!
//! A 1 kHz loop plays the board: each axis' angle follows its reference through a first-order
//! lag whose gain is the parameter `gain0`/`gain1`; `a` arms, `d` disarms, changes are
//! accepted in range (`lag` only while disarmed), `q` ends the run. The summary goes to stdout.
//! `LIVE_VIEW_PANIC_AT=PERIOD` panics at that period (the terminal is given back first).

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use twinrotor_link::{ArmState, Faults, ParamRefusal, StatusReason};
use twinrotor_sim::controllers::ControllerId;
use twinrotor_sim::live::{LiveTerminal, LiveView, Tee, TelemetryStream, default_target};
use twinrotor_sim::pil::console::{Console, Notice, Request};
use twinrotor_sim::pil::lockstep::{Answer, Status};
use twinrotor_sim::pil::params::BoardParam;
use twinrotor_sim::pil::stream::Telemetry;
use twinrotor_sim::scenario::PlantKind;

fn param(index: u8, name: &str, value: f32, max: f32, live: bool) -> BoardParam {
    BoardParam {
        index,
        name: name.into(),
        unit: "1/s".into(),
        min: 0.0,
        max,
        value,
        live,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().map_or(Ok(30.0), |s| s.parse())?;
    let target: SocketAddr = args.next().map_or(Ok(default_target()), |s| s.parse())?;
    let mut table = vec![
        param(0, "gain0", 4.0, 20.0, true),
        param(1, "gain1", 2.0, 20.0, true),
        param(2, "lag", 1.0, 5.0, false),
    ];
    let view = LiveView::new(PlantKind::Trms, ControllerId::Fuzzy, table.clone(), 10.0)
        .with_note(format!("udp → {target}"));
    let stream = TelemetryStream::new(PlantKind::Trms, target)?;
    let mut console = Tee(LiveTerminal::start(view)?, stream);

    // `LIVE_VIEW_PANIC_AT=PERIOD`: panic there, to see the terminal given back first.
    let panic_at: Option<usize> = std::env::var("LIVE_VIEW_PANIC_AT")
        .ok()
        .and_then(|s| s.parse().ok());
    let dt = 1e-3;
    let mut state = ArmState::Disarmed;
    let mut angle = [0.0f32; 2];
    let start = Instant::now();
    let mut late = Duration::ZERO;
    // Longest the loop spent in the console in one period (the lock, the UDP send).
    let mut in_console = Duration::ZERO;
    // Periods that spent over 0.1 ms and over 1 ms in it.
    let (mut over_100us, mut over_1ms) = (0usize, 0usize);
    let periods = (seconds / dt) as usize;
    let mut ended = periods;
    'run: for k in 0..periods {
        let due = start + Duration::from_secs_f64(k as f64 * dt);
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        late = late.max(Instant::now().saturating_duration_since(due));
        let entered = Instant::now();
        while let Some(request) = console.next_request(k) {
            let notice = match request {
                Request::Stop => {
                    ended = k;
                    break 'run;
                }
                Request::Arm | Request::Disarm => {
                    state = if request == Request::Arm {
                        ArmState::Armed
                    } else {
                        ArmState::Disarmed
                    };
                    Notice::Status(Status {
                        state,
                        reason: StatusReason::NONE,
                        valid_readings: 10,
                    })
                }
                Request::Set { index, value } => match table.get_mut(usize::from(index)) {
                    None => Notice::Refused {
                        index,
                        reason: ParamRefusal::UNKNOWN_INDEX,
                    },
                    Some(p) if !p.live && state == ArmState::Armed => Notice::Refused {
                        index,
                        reason: ParamRefusal::NOT_LIVE,
                    },
                    Some(p) if !(p.min..=p.max).contains(&value) => Notice::Refused {
                        index,
                        reason: ParamRefusal::OUT_OF_RANGE,
                    },
                    Some(p) => {
                        p.value = value;
                        Notice::Accepted {
                            index,
                            value,
                            checksum: 0x1234_5678 ^ value.to_bits(),
                        }
                    }
                },
            };
            console.notice(&notice);
        }
        if panic_at == Some(k) {
            panic!("LIVE_VIEW_PANIC_AT={k}");
        }
        let t = k as f64 * dt;
        let reference = [
            (0.3 * (0.4 * t).sin() as f32, 0.0),
            (
                if ((t / 5.0) as u64).is_multiple_of(2) {
                    0.2
                } else {
                    -0.2
                },
                0.0,
            ),
        ];
        let mut u = [0.0f32; 2];
        let mut faults = Faults::NONE;
        if state == ArmState::Armed {
            for i in 0..2 {
                u[i] = (table[i].value * (reference[i].0 - angle[i])).clamp(-2.0, 2.0);
                if u[i].abs() >= 2.0 {
                    faults |= Faults::SATURATED;
                }
                angle[i] += dt as f32 * u[i] / table[2].value;
            }
        } else {
            faults |= Faults::DISARMED;
        }
        console.telemetry(&Telemetry {
            period: k,
            t,
            reference,
            answer: Answer { u, faults, angle },
        });
        let spent = entered.elapsed();
        in_console = in_console.max(spent);
        over_100us += usize::from(spent > Duration::from_micros(100));
        over_1ms += usize::from(spent > Duration::from_millis(1));
    }
    let Tee(live, stream) = console;
    let (view, ui) = live.finish();
    ui?;
    println!(
        "ended after {ended} of {periods} periods; latest a period began late: {late:?}; \
         in the console: longest {in_console:?}, over 0.1 ms {over_100us}, over 1 ms \
         {over_1ms} periods; {} datagrams to {target} ({} dropped); final state {:?}; gain0 = {}",
        stream.sent(),
        stream.dropped(),
        view.state(),
        view.params().next().map_or(f32::NAN, |p| p.value),
    );
    Ok(())
}
