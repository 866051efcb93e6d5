use std::net::UdpSocket;
use std::num::NonZeroUsize;
use std::time::{Duration, Instant};

use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use twinrotor_link::{ArmState, Faults, ParamRefusal, StatusReason};

use super::*;
use crate::controllers::ControllerId;
use crate::pil::console::{Console, Notice, Request, Schedule};
use crate::pil::lockstep::{Answer, Status};
use crate::pil::params::BoardParam;
use crate::pil::stream::Telemetry;
use crate::scenario::PlantKind;

fn param(index: u8, name: &str, value: f32, min: f32, max: f32, live: bool) -> BoardParam {
    BoardParam {
        index,
        name: name.into(),
        unit: "V/rad".into(),
        min,
        max,
        value,
        live,
    }
}

fn params() -> Vec<BoardParam> {
    vec![
        param(0, "k0.th", 2.0, 0.0, 2.05, true),
        param(1, "k1.th", 0.5, 0.1, 5.0, false),
        param(2, "own0.kp", 0.0, -1.0, 1.0, true),
    ]
}

fn view() -> LiveView {
    LiveView::new(PlantKind::Trms, ControllerId::Fuzzy, params(), 10.0)
}

fn row(period: usize, faults: Faults) -> Telemetry {
    let t = period as f64 * 1e-3;
    Telemetry {
        period,
        t,
        reference: [((t.sin() * 0.2) as f32, 0.0), (0.1, 0.0)],
        answer: Answer {
            u: [1.25, -0.5],
            faults,
            angle: [(t.sin() * 0.19) as f32, 0.09],
        },
        checksum: 0x1234_5678,
    }
}

fn press(v: &mut LiveView, code: KeyCode) {
    v.key(KeyEvent::new(code, KeyModifiers::NONE));
}

fn typed(v: &mut LiveView, text: &str) {
    for c in text.chars() {
        press(v, KeyCode::Char(c));
    }
}

fn requests(v: &mut LiveView) -> Vec<Request> {
    std::iter::from_fn(|| v.next_request(0)).collect()
}

fn armed(v: &mut LiveView) {
    v.notice(&Notice::Status(Status {
        state: ArmState::Armed,
        reason: StatusReason::NONE,
        valid_readings: 10,
    }));
}

fn shown(v: &LiveView) -> String {
    v.shown().map(|s| s.text.clone()).unwrap_or_default()
}

fn render(v: &LiveView, width: u16, height: u16) -> Buffer {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("test backend");
    terminal.draw(|f| v.draw(f)).expect("draw");
    terminal.backend().buffer().clone()
}

fn text(buffer: &Buffer) -> String {
    let area = buffer.area;
    (0..area.height)
        .map(|y| {
            (0..area.width)
                .map(|x| buffer[(x, y)].symbol())
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_view_at_80x24_shows_axes_state_faults_parameters_and_keys() {
    let mut v = view().with_note("udp → 127.0.0.1:9870");
    armed(&mut v);
    for k in 0..3000 {
        v.telemetry(&row(k, Faults::SATURATED));
    }
    let screen = text(&render(&v, 80, 24));
    println!("{screen}");
    for needle in [
        "pitch",
        "yaw",
        "ARMED",
        "SATURATED",
        "k0.th",
        "own0.kp",
        "not live",
        "a arm",
        "q stop",
        "+/- step",
        "trms",
        "fuzzy",
        "[V]",
        "udp → 127.0.0.1:9870",
    ] {
        assert!(screen.contains(needle), "{needle:?} not on the screen");
    }
    // The selected parameter with its value.
    let line = screen
        .lines()
        .find(|l| l.contains("k0.th"))
        .expect("k0.th on a line");
    assert!(line.contains('▶') && line.contains(" 2 "), "{line}");
}

#[test]
fn the_view_draws_before_any_answer_and_on_a_tiny_terminal() {
    let v = LiveView::new(PlantKind::Tras, ControllerId::Dilqr, Vec::new(), 5.0);
    let screen = text(&render(&v, 80, 24));
    assert!(screen.contains("horizontal") && screen.contains("vertical"));
    assert!(screen.contains("WAITING"));
    assert!(screen.contains("no parameter table"));
    // Nothing panics on terminals too small to hold it.
    for (w, h) in [(1, 1), (10, 5), (20, 8), (40, 12)] {
        render(&v, w, h);
        render(&view(), w, h);
    }
}

#[test]
fn the_help_overlay_and_the_entry_line_show() {
    let mut v = view();
    press(&mut v, KeyCode::Char('?'));
    let screen = text(&render(&v, 80, 24));
    assert!(screen.contains("keys (? or Esc closes)"), "{screen}");
    // Esc closes the help; it does not stop the run.
    press(&mut v, KeyCode::Esc);
    assert!(!v.stopping());
    let screen = text(&render(&v, 80, 24));
    assert!(!screen.contains("keys (? or Esc closes)"));
    press(&mut v, KeyCode::Char('e'));
    typed(&mut v, "1.5");
    let screen = text(&render(&v, 80, 24));
    assert!(screen.contains("k0.th = 1.5"), "{screen}");
    assert!(screen.contains("Enter send"));
}

#[test]
fn keys_arm_disarm_and_stop_once() {
    let mut v = view();
    press(&mut v, KeyCode::Char('a'));
    press(&mut v, KeyCode::Char('d'));
    press(&mut v, KeyCode::Char(' '));
    assert_eq!(
        requests(&mut v),
        [Request::Arm, Request::Disarm, Request::Disarm]
    );
    v.key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL));
    assert!(v.stopping());
    press(&mut v, KeyCode::Char('q'));
    press(&mut v, KeyCode::Char('a'));
    assert_eq!(requests(&mut v), [Request::Stop]);

    for code in [KeyCode::Char('q'), KeyCode::Esc] {
        let mut v = view();
        press(&mut v, code);
        assert_eq!(requests(&mut v), [Request::Stop], "{code:?}");
    }
    // A release does nothing (terminals that report them).
    let mut v = view();
    v.key(KeyEvent::new_with_kind(
        KeyCode::Char('a'),
        KeyModifiers::NONE,
        KeyEventKind::Release,
    ));
    assert_eq!(requests(&mut v), []);
}

#[test]
fn selection_stays_in_the_table() {
    let mut v = view();
    press(&mut v, KeyCode::Up);
    assert_eq!(v.selected(), 0);
    for _ in 0..5 {
        press(&mut v, KeyCode::Down);
    }
    assert_eq!(v.selected(), 2);
    press(&mut v, KeyCode::Char('k'));
    assert_eq!(v.selected(), 1);
    let mut empty = LiveView::new(PlantKind::Trms, ControllerId::Lqr, Vec::new(), 1.0);
    press(&mut empty, KeyCode::Down);
    press(&mut empty, KeyCode::Char('+'));
    assert_eq!(empty.selected(), 0);
    assert_eq!(requests(&mut empty), []);
    assert!(shown(&empty).contains("no parameters"));
}

#[test]
fn a_step_is_5_percent_clamped_to_the_range() {
    let mut v = view();
    // k0.th = 2.0 in [0, 2.05]: +5 % would be 2.1, clamped to 2.05.
    press(&mut v, KeyCode::Char('+'));
    assert_eq!(
        requests(&mut v),
        [Request::Set {
            index: 0,
            value: 2.05
        }]
    );
    // From the value sent: at the maximum now.
    press(&mut v, KeyCode::Char('+'));
    assert_eq!(requests(&mut v), []);
    assert!(shown(&v).contains("at its maximum 2.05"), "{}", shown(&v));
    press(&mut v, KeyCode::Char('-'));
    let [Request::Set { index: 0, value }] = requests(&mut v)[..] else {
        panic!("one set");
    };
    assert!((value - 2.05 * 0.95).abs() < 1e-6);

    // A zero value steps by 1 % of its range.
    press(&mut v, KeyCode::Down);
    press(&mut v, KeyCode::Down);
    press(&mut v, KeyCode::Char('-'));
    assert_eq!(
        requests(&mut v),
        [Request::Set {
            index: 2,
            value: -0.02
        }]
    );
}

#[test]
fn a_non_live_parameter_is_refused_here_while_armed() {
    let mut v = view();
    armed(&mut v);
    press(&mut v, KeyCode::Down);
    press(&mut v, KeyCode::Char('+'));
    press(&mut v, KeyCode::Char('e'));
    assert_eq!(requests(&mut v), []);
    assert_eq!(v.entry(), None);
    assert!(shown(&v).contains("k1.th is not live-tunable while armed"));
    // Disarmed, it may change.
    v.telemetry(&row(1, Faults::DISARMED));
    press(&mut v, KeyCode::Char('+'));
    assert_eq!(
        requests(&mut v),
        [Request::Set {
            index: 1,
            value: 0.525
        }]
    );
}

#[test]
fn a_typed_value_is_parsed_and_range_checked_before_it_is_sent() {
    let mut v = view();
    press(&mut v, KeyCode::Enter);
    typed(&mut v, "1.2.3");
    press(&mut v, KeyCode::Enter);
    assert!(
        shown(&v).contains("not a number: \"1.2.3\""),
        "{}",
        shown(&v)
    );
    assert_eq!(v.entry(), Some("1.2.3"));
    for _ in 0..5 {
        press(&mut v, KeyCode::Backspace);
    }
    typed(&mut v, "9x");
    press(&mut v, KeyCode::Enter);
    assert!(shown(&v).contains("outside [0, 2.05]"), "{}", shown(&v));
    press(&mut v, KeyCode::Backspace);
    typed(&mut v, "1e-3");
    press(&mut v, KeyCode::Enter);
    assert_eq!(v.entry(), None);
    assert_eq!(
        requests(&mut v),
        [Request::Set {
            index: 0,
            value: 1e-3
        }]
    );
    // Esc cancels the entry, not the run; q stops also while typing.
    press(&mut v, KeyCode::Char('e'));
    press(&mut v, KeyCode::Esc);
    assert_eq!(v.entry(), None);
    assert!(!v.stopping());
    press(&mut v, KeyCode::Char('e'));
    press(&mut v, KeyCode::Char('q'));
    assert!(v.stopping());
    assert_eq!(requests(&mut v), [Request::Stop]);
}

#[test]
fn notices_update_the_table_and_the_notice_line() {
    let mut v = view();
    press(&mut v, KeyCode::Char('-'));
    let _ = requests(&mut v);
    v.notice(&Notice::Accepted {
        index: 0,
        value: 1.9,
        checksum: 0xDEAD_BEEF,
    });
    assert_eq!(v.params().next().map(|p| p.value), Some(1.9));
    assert!(shown(&v).contains("k0.th = 1.9 accepted (checksum 0xdeadbeef)"));
    press(&mut v, KeyCode::Char('-'));
    v.notice(&Notice::Refused {
        index: 0,
        reason: ParamRefusal::UNSTABLE,
    });
    assert_eq!(v.params().next().map(|p| p.value), Some(1.9));
    assert!(
        shown(&v).contains("k0.th = 1.805 refused: fails the stability check"),
        "{}",
        shown(&v)
    );
    assert_eq!(v.shown().map(|s| s.level), Some(Level::Warn));
    v.notice(&Notice::Status(Status {
        state: ArmState::Disarmed,
        reason: StatusReason::CHECKSUM_MISMATCH,
        valid_readings: 0,
    }));
    assert_eq!(v.state(), Some(ArmState::Disarmed));
    assert!(shown(&v).contains("disarmed (rig/gains checksum mismatch)"));
    let screen = text(&render(&v, 80, 24));
    assert!(screen.contains("checksum mismatch"));
}

#[test]
fn the_window_is_bounded_for_any_run_length() {
    let mut v = view();
    // 100 s at 1 kHz into a 10 s window.
    for k in 0..100_000 {
        v.telemetry(&row(k, Faults::NONE));
        assert!(v.points().len() <= MAX_POINTS + 1);
    }
    let points: Vec<_> = v.points().collect();
    assert!(points.len() >= MAX_POINTS - 1, "{}", points.len());
    let (first, last) = (points[0].t, points[points.len() - 1].t);
    assert!(last > 99.9 && first >= last - 10.0, "{first}..{last}");
    // Time going back (a new run) starts again.
    v.telemetry(&row(0, Faults::NONE));
    assert_eq!(v.points().len(), 1);
}

#[test]
fn format_value_is_short() {
    assert_eq!(format_value(2.05), "2.05");
    assert_eq!(format_value(0.0), "0");
    assert_eq!(format_value(123.456_79), "123.46");
    assert_eq!(format_value(1e-5), "1.000e-5");
    assert_eq!(format_value(-0.5), "-0.5");
}

#[test]
fn the_udp_stream_sends_json_plotjuggler_reads_from_a_loopback_socket() {
    let receiver = UdpSocket::bind("127.0.0.1:0").expect("bind");
    receiver
        .set_read_timeout(Some(Duration::from_secs(2)))
        .expect("timeout");
    let target = receiver.local_addr().expect("addr");
    let mut stream = TelemetryStream::new(PlantKind::Trms, target).expect("stream");
    let local = stream.local_addr().expect("local");
    assert!(local.ip().is_loopback(), "{local}");
    assert_eq!(stream.target(), target);

    let mut r = row(1234, Faults::SATURATED);
    r.answer.angle[1] = f32::NAN;
    assert!(stream.send(&r).expect("send"));
    stream.telemetry(&row(1235, Faults::DISARMED));
    assert_eq!(stream.sent(), 2);
    assert_eq!(stream.next_request(0), None);

    let mut buf = [0u8; 2048];
    let (n, from) = receiver.recv_from(&mut buf).expect("datagram");
    assert_eq!(from, local);
    let json: serde_json::Value = serde_json::from_slice(&buf[..n]).expect("json");
    assert_eq!(json["t"], 1.234);
    assert_eq!(json["period"], 1234);
    assert_eq!(json["config_checksum"], 0x1234_5678);
    assert_eq!(json["state"], "armed");
    assert_eq!(json["armed"], true);
    assert_eq!(json["faults"], "SATURATED");
    assert_eq!(json["fault_bits"], 2);
    assert_eq!(json["flag"]["SATURATED"], true);
    assert_eq!(json["flag"]["FAILSAFE"], false);
    assert_eq!(json["pitch"]["u"], 1.25);
    assert_eq!(json["yaw"]["ref"], 0.1);
    assert_eq!(json["yaw"]["angle"], serde_json::Value::Null);
    let pitch = &json["pitch"];
    let error = pitch["ref"].as_f64().unwrap_or(f64::NAN) - pitch["angle"].as_f64().unwrap_or(0.0);
    assert!((pitch["error"].as_f64().unwrap_or(f64::NAN) - error).abs() < 1e-6);
    // Only numbers or booleans besides the two strings (PlotJuggler plots those).
    let (n, _) = receiver.recv_from(&mut buf).expect("datagram");
    let json: serde_json::Value = serde_json::from_slice(&buf[..n]).expect("json");
    assert_eq!(json["state"], "disarmed");
    assert_eq!(json["armed"], false);
    assert!(json["pitch"]["angle"].is_number());
}

#[test]
fn the_udp_stream_binds_to_loopback_by_default_and_decimates() {
    let target = default_target();
    assert_eq!(target.to_string(), "127.0.0.1:9870");
    let stream = TelemetryStream::new(PlantKind::Tras, target).expect("stream");
    assert!(stream.local_addr().expect("addr").ip().is_loopback());
    assert!(
        bind_address_for("[::1]:9870".parse().expect("v6"))
            .ip()
            .is_loopback()
    );
    assert!(
        bind_address_for("192.0.2.7:9870".parse().expect("v4"))
            .ip()
            .is_unspecified()
    );

    let receiver = UdpSocket::bind("127.0.0.1:0").expect("bind");
    receiver
        .set_read_timeout(Some(Duration::from_secs(2)))
        .expect("timeout");
    let mut stream = TelemetryStream::new(PlantKind::Tras, receiver.local_addr().expect("addr"))
        .expect("stream")
        .every(NonZeroUsize::new(10).expect("10"));
    let sent: Vec<bool> = (0..25)
        .map(|k| stream.send(&row(k, Faults::NONE)).expect("send"))
        .collect();
    assert_eq!(sent.iter().filter(|s| **s).count(), 3);
    let mut buf = [0u8; 2048];
    for period in [0, 10, 20] {
        let (n, _) = receiver.recv_from(&mut buf).expect("datagram");
        let json: serde_json::Value = serde_json::from_slice(&buf[..n]).expect("json");
        assert_eq!(json["period"], period);
        assert!(json["horizontal"]["ref"].is_number() && json["vertical"]["u"].is_number());
    }
}

#[test]
fn a_datagram_is_one_line_of_json_with_nan_as_null() {
    let mut r = row(7, Faults::INPUT | Faults::DISARMED);
    r.answer.u = [f32::INFINITY, f32::NAN];
    let text = datagram(["pitch", "yaw"], &r);
    assert!(!text.contains('\n'));
    let json: serde_json::Value = serde_json::from_str(&text).expect("json");
    assert_eq!(json["faults"], "INPUT|DISARMED");
    assert_eq!(json["pitch"]["u"], serde_json::Value::Null);
}

#[test]
fn a_tee_takes_requests_from_each_and_tells_all() {
    let mut live = view();
    press(&mut live, KeyCode::Char('a'));
    let schedule = Schedule::new(vec![crate::pil::console::Change {
        period: 0,
        index: 2,
        value: 0.5,
    }]);
    let mut tee = Tee(live, schedule);
    let sent: Vec<_> = std::iter::from_fn(|| tee.next_request(0)).collect();
    assert_eq!(
        sent,
        [
            Request::Arm,
            Request::Set {
                index: 2,
                value: 0.5
            }
        ]
    );
    tee.notice(&Notice::Accepted {
        index: 2,
        value: 0.5,
        checksum: 1,
    });
    tee.telemetry(&row(3, Faults::NONE));
    assert_eq!(tee.1.answers.len(), 1);
    assert_eq!(tee.0.params().nth(2).map(|p| p.value), Some(0.5));
    assert_eq!(tee.0.points().len(), 1);

    let mut schedule = Schedule::new(Vec::new());
    let mut live = view();
    press(&mut live, KeyCode::Char('q'));
    let mut all = Consoles::new();
    all.push(live);
    all.push(&mut schedule);
    assert_eq!(all.next_request(0), Some(Request::Stop));
    assert_eq!(all.next_request(0), None);
    all.notice(&Notice::Refused {
        index: 9,
        reason: ParamRefusal::UNKNOWN_INDEX,
    });
    drop(all);
    assert_eq!(schedule.answers.len(), 1);
}

/// `cargo test -p twinrotor-sim --release --lib live::tests::draw_cost -- --ignored --nocapture`
#[test]
#[ignore = "a timing, not a check"]
fn draw_cost() {
    let mut v = view();
    armed(&mut v);
    for k in 0..20_000 {
        v.telemetry(&row(k, Faults::SATURATED));
    }
    for (w, h) in [(80, 24), (200, 50)] {
        let mut terminal = Terminal::new(TestBackend::new(w, h)).expect("test backend");
        let n = 500;
        let start = Instant::now();
        for _ in 0..n {
            terminal.draw(|f| v.draw(f)).expect("draw");
        }
        let per = start.elapsed() / n;
        let start = Instant::now();
        for _ in 0..n {
            std::hint::black_box(v.clone());
        }
        let clone = start.elapsed() / n;
        println!("{w}x{h}: draw {per:?} per frame (TestBackend), snapshot clone {clone:?}");
    }
}

#[test]
fn a_stream_with_no_listener_neither_fails_nor_blocks() {
    // A port nobody listens on (bound, then closed).
    let target = UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .expect("a free port");
    let mut stream = TelemetryStream::new(PlantKind::Trms, target).expect("stream");
    let start = Instant::now();
    for k in 0..1000 {
        stream.telemetry(&row(k, Faults::NONE));
    }
    assert_eq!(stream.sent() + stream.dropped(), 1000);
    assert!(
        start.elapsed() < Duration::from_secs(1),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn a_window_that_is_not_positive_is_10_s() {
    for window_s in [0.0, -1.0, f64::NAN] {
        let mut v = LiveView::new(PlantKind::Trms, ControllerId::Fuzzy, params(), window_s);
        for k in 0..20_000 {
            v.telemetry(&row(k, Faults::NONE));
        }
        let first = v.points().next().map_or(f64::NAN, |p| p.t);
        assert!((first - 10.0).abs() < 0.05, "{window_s}: {first}");
    }
}

#[test]
fn caps_lock_arms_disarms_and_stops_too() {
    let mut v = view();
    typed(&mut v, "ADQ");
    assert_eq!(
        requests(&mut v),
        [Request::Arm, Request::Disarm, Request::Stop]
    );
}
