//! The host side of PIL/HIL against fake firmware on a pseudo terminal and on loopback TCP:
//! the lockstep, the serial port path, and every bounded failure, without QEMU or a board.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::thread;
use std::time::{Duration, Instant};

use serialport::{SerialPort, TTYPort};
use twinrotor_link::{
    ControllerId, Faults, FrameDecoder, LinkError, MAX_FRAME_LEN, Message, PROTOCOL_VERSION, encode,
};

use super::*;

fn frame(msg: &Message) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME_LEN];
    encode(msg, &mut buf).unwrap().to_vec()
}

const TRAS_HELLO: Message = Message::Hello {
    protocol_version: PROTOCOL_VERSION,
    controller: ControllerId::Dilqr,
    period_us: 10_000,
};

/// How the fake firmware misbehaves.
#[derive(Clone, Copy, PartialEq)]
enum Fault {
    None,
    Silent,
    CorruptCommand,
    HangUpAfterHello,
}

/// A board: `Hello`, then the firmware runtime's answer to every message, until `Stop`.
fn fake_board(mut port: impl Read + Write, fault: Fault) {
    if fault == Fault::Silent {
        thread::sleep(Duration::from_secs(2));
        return;
    }
    port.write_all(&frame(&TRAS_HELLO)).unwrap();
    if fault == Fault::HangUpAfterHello {
        return;
    }
    let mut firmware = HostRuntime::new(ControllerId::Dilqr).unwrap();
    let mut decoder = FrameDecoder::new();
    let mut buf = [0u8; 64];
    let deadline = Instant::now() + Duration::from_secs(20);
    while Instant::now() < deadline {
        let n = match port.read(&mut buf) {
            Ok(0) => return,
            Ok(n) => n,
            Err(_) => continue, // timeouts
        };
        for &byte in &buf[..n] {
            match decoder.push(byte) {
                Some(Ok(m)) => {
                    let reply = match firmware.respond(&m) {
                        Ok(Some(reply)) => reply,
                        Ok(None) => continue,
                        // Stop. A board keeps its end open while it resets: hanging up at once
                        // would fail the host's drain of the Stop it is still sending.
                        Err(_) => {
                            thread::sleep(Duration::from_millis(300));
                            return;
                        }
                    };
                    let mut bytes = frame(&reply);
                    if fault == Fault::CorruptCommand && matches!(reply, Message::Command { .. }) {
                        let i = bytes.len() / 2;
                        bytes[i] ^= if bytes[i] == 1 { 2 } else { 1 };
                    }
                    port.write_all(&bytes).unwrap();
                }
                Some(Err(error)) => panic!("fake board got a bad frame: {error}"),
                None => {}
            }
        }
    }
}

fn pty_board(fault: Fault) -> (Box<dyn SerialPort>, thread::JoinHandle<()>) {
    let (mut master, slave) = TTYPort::pair().unwrap();
    master.set_timeout(Duration::from_millis(50)).unwrap();
    let board = thread::spawn(move || fake_board(master, fault));
    (Box::new(slave), board)
}

fn quick_timeouts() -> Timeouts {
    Timeouts {
        hello: Duration::from_millis(500),
        frame: Duration::from_millis(500),
        close: Duration::ZERO,
    }
}

#[test]
fn hil_over_a_serial_port_equals_the_host_replay() {
    let plan = Plan::new(ControllerId::Dilqr, Some("tras-step"), Some(2.0)).unwrap();
    let (port, board) = pty_board(Fault::None);
    let mut target = LinkTarget::new(port, quick_timeouts(), false);
    let (report, run) = plan.run(&mut target).unwrap();
    board.join().unwrap();
    let (reference_report, reference) = plan.run_reference().unwrap();
    assert_eq!(run.answers.len(), 201);
    assert_eq!(
        lockstep::first_difference(&run.answers, &reference.answers),
        None
    );
    assert_eq!(report, reference_report);
    assert_eq!(run.hello.controller, ControllerId::Dilqr);
    // The plant moved towards the 0.8 rad horizontal step.
    assert!(run.trajectory.angle[0].last().copied().unwrap() > 0.05);
}

#[test]
fn a_silent_board_is_a_bounded_clear_error() {
    let plan = Plan::new(ControllerId::Dilqr, None, Some(1.0)).unwrap();
    let (port, _board) = pty_board(Fault::Silent);
    let started = Instant::now();
    let error = plan
        .run(&mut LinkTarget::new(port, quick_timeouts(), false))
        .unwrap_err();
    assert!(started.elapsed() < Duration::from_secs(2), "bounded wait");
    assert!(matches!(error, PilError::Timeout { .. }), "{error:?}");
    assert!(error.to_string().contains("Hello"), "{error}");
}

/// A fake firmware on a loopback TCP connection, as QEMU's serial port would be.
fn tcp_board(fault: Fault) -> TcpStream {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    thread::spawn(move || {
        let (stream, _) = listener.accept().unwrap();
        stream
            .set_read_timeout(Some(Duration::from_millis(50)))
            .unwrap();
        fake_board(stream, fault);
    });
    TcpStream::connect(addr).unwrap()
}

#[test]
fn a_corrupt_command_frame_is_a_clear_error() {
    let plan = Plan::new(ControllerId::Dilqr, None, Some(1.0)).unwrap();
    let stream = tcp_board(Fault::CorruptCommand);
    let error = plan
        .run(&mut LinkTarget::new(stream, quick_timeouts(), true))
        .unwrap_err();
    match &error {
        PilError::Frame { error, during } => {
            assert_eq!(*error, LinkError::BadCrc);
            assert!(during.contains("period 0"), "{during}");
        }
        other => panic!("{other:?}"),
    }
    assert!(error.to_string().starts_with("corrupt frame"), "{error}");
}

#[test]
fn a_firmware_that_hangs_up_is_a_clear_error() {
    let plan = Plan::new(ControllerId::Dilqr, None, Some(1.0)).unwrap();
    let stream = tcp_board(Fault::HangUpAfterHello);
    let error = plan
        .run(&mut LinkTarget::new(stream, quick_timeouts(), true))
        .unwrap_err();
    // Closed while sending the first measurement or while waiting for its command.
    assert!(
        matches!(&error, PilError::Closed { during } if during.contains("period 0")
            || during.contains("Hello")),
        "{error:?}"
    );
    assert!(error.to_string().starts_with("the link closed"), "{error}");
}

#[test]
fn hello_mismatches_are_refused() {
    let hello = Hello {
        protocol_version: PROTOCOL_VERSION,
        controller: ControllerId::Dilqr,
        period_us: 10_000,
    };
    assert!(lockstep::check_hello(&hello, ControllerId::Dilqr, 0.01).is_ok());
    let wrong_controller = lockstep::check_hello(&hello, ControllerId::Ccpid, 0.01);
    assert!(wrong_controller.unwrap_err().to_string().contains("Dilqr"));
    assert!(lockstep::check_hello(&hello, ControllerId::Dilqr, 0.001).is_err());
    let old = Hello {
        protocol_version: PROTOCOL_VERSION + 1,
        ..hello
    };
    assert!(lockstep::check_hello(&old, ControllerId::Dilqr, 0.01).is_err());
}

#[test]
fn the_replay_flags_saturation_like_the_firmware() {
    // A 0.8 rad step from rest drives the DILQRC into its ±1 limit within the first second.
    let plan = Plan::new(ControllerId::Dilqr, Some("tras-step"), Some(1.0)).unwrap();
    let (_, run) = plan.run_reference().unwrap();
    let at_limit = |a: &Answer| a.u.iter().any(|u| u.abs() >= 1.0);
    assert!(run.answers.iter().any(at_limit));
    for a in &run.answers {
        assert_eq!(a.faults.contains(Faults::SATURATED), at_limit(a), "{a:?}");
        assert!(!a.faults.contains(Faults::INPUT), "{a:?}");
    }
}

#[test]
fn fault_flags_are_reported_by_name_with_counts() {
    let answer = |bits| Answer {
        u: [0.0; 2],
        faults: Faults::from_bits(bits),
        angle: [0.0; 2],
    };
    let answers = [answer(0x02), answer(0x12), answer(0), answer(0x80)];
    assert_eq!(
        fault_counts(&answers),
        vec![
            ("SATURATED".to_string(), 2),
            ("LINK".to_string(), 1),
            ("CHECK".to_string(), 1)
        ]
    );
    assert_eq!(
        flag_summary(&answers).unwrap(),
        "SATURATED on 2 periods, LINK on 1 periods, CHECK on 1 periods"
    );
    assert_eq!(flag_summary(&answers[2..3]), None);
    assert_eq!(thousands(10_883), "10,883");
    assert_eq!(thousands(999), "999");
    assert_eq!(thousands(1_000_000), "1,000,000");
    assert_eq!(thousands(0), "0");
}

#[test]
fn answers_are_compared_bit_by_bit_and_in_length() {
    let answer = |u: f32, faults: u8| Answer {
        u: [u, 0.0],
        faults: Faults::from_bits(faults),
        angle: [0.5, -0.5],
    };
    let a = [answer(1.0, 0), answer(2.0, 0), answer(3.0, 0)];
    assert_eq!(lockstep::first_difference(&a, &a), None);
    // -0.0 and 0.0 compare equal as floats, not as bits; a flag alone is a difference.
    let mut b = a;
    b[1] = answer(2.0, 0x02);
    assert_eq!(
        lockstep::first_difference(&a, &b),
        Some((1, Some(a[1]), Some(b[1])))
    );
    let zero = [answer(0.0, 0)];
    let negative_zero = [answer(-0.0, 0)];
    assert!(lockstep::first_difference(&zero, &negative_zero).is_some());
    // A shorter sequence differs where it ends.
    assert_eq!(
        lockstep::first_difference(&a[..2], &a),
        Some((2, None, Some(a[2])))
    );
    // Streamed, the same answer; only the first difference is kept.
    let mut c = lockstep::Comparison::default();
    c.add(Some(a[0]), Some(a[0]));
    c.add(Some(a[1]), Some(b[1]));
    c.add(Some(a[2]), None);
    assert_eq!(c.compared(), 3);
    assert_eq!(c.first_difference(), Some((1, Some(a[1]), Some(b[1]))));
}
