//! Tests against independent references: a bitwise CRC-16, a textbook COBS encoder, postcard
//! wire bytes written out by hand from postcard's format specification.

extern crate std;

use std::{vec, vec::Vec};

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestRunner;

use crate::frame::frame_decoded;
use crate::message::MESSAGE_KINDS;
use crate::*;

// ---------------------------------------------------------------------------------------------
// References and helpers

/// Bitwise CRC-16/IBM-3740 (poly 0x1021, init 0xFFFF, MSB first, no xorout).
fn crc16_reference(bytes: &[u8]) -> u16 {
    let mut crc: u16 = 0xFFFF;
    for &b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// Textbook COBS encoder (Cheshire & Baker), without the delimiter.
fn cobs_reference(data: &[u8]) -> Vec<u8> {
    let mut out = vec![0];
    let (mut code_at, mut code) = (0, 1u8);
    for &b in data {
        if b == 0 {
            out[code_at] = code;
            code_at = out.len();
            out.push(0);
            code = 1;
        } else {
            out.push(b);
            code += 1;
            if code == 0xFF {
                out[code_at] = code;
                code_at = out.len();
                out.push(0);
                code = 1;
            }
        }
    }
    out[code_at] = code;
    out
}

/// The frame a conforming implementation must send for this postcard payload.
fn frame_reference(payload: &[u8]) -> Vec<u8> {
    let mut decoded = payload.to_vec();
    decoded.extend_from_slice(&crc16_reference(payload).to_le_bytes());
    let mut frame = cobs_reference(&decoded);
    frame.push(0);
    frame
}

/// Every field as raw bits, so that NaN payloads and -0.0 compare exactly.
fn fields(msg: &Message) -> Vec<u64> {
    let f = |x: &[f32; 2]| x.map(|v| u64::from(v.to_bits()));
    match *msg {
        Message::Hello {
            protocol_version,
            controller,
            period_us,
        } => {
            vec![
                0,
                protocol_version.into(),
                controller as u64,
                period_us.into(),
            ]
        }
        Message::Measurement {
            seq,
            time_us,
            counts,
            reference,
            reference_rate,
        } => {
            let mut v = vec![1, seq.into(), time_us];
            v.extend(counts.map(|c| u64::from(c as u32)));
            v.extend(f(&reference));
            v.extend(f(&reference_rate));
            v
        }
        Message::Command {
            seq,
            u,
            faults,
            angle,
        } => {
            let mut v = vec![2, seq.into()];
            v.extend(f(&u));
            v.push(faults.bits().into());
            v.extend(f(&angle));
            v
        }
        Message::Stop { reason } => vec![3, reason.code().into()],
        Message::Arm {
            protocol_version,
            controller,
            period_us,
            config_checksum,
        } => vec![
            4,
            protocol_version.into(),
            controller as u64,
            period_us.into(),
            config_checksum.into(),
        ],
        Message::Disarm => vec![5],
        Message::Status {
            state,
            reason,
            valid_readings,
        } => vec![6, state as u64, reason.code().into(), valid_readings.into()],
        Message::CheckPulse { motor, command } => {
            vec![7, motor.into(), command.to_bits().into()]
        }
        Message::ParamList { index } => vec![8, index.into()],
        Message::ParamInfo {
            index,
            name,
            unit,
            min,
            max,
            value,
            live,
        } => {
            let mut v = vec![9, index.into()];
            v.extend(name.map(u64::from));
            v.extend(unit.map(u64::from));
            v.extend([min, max, value].map(|x| u64::from(x.to_bits())));
            v.push(live.into());
            v
        }
        Message::ParamSet { index, value } => vec![10, index.into(), value.to_bits().into()],
        Message::ParamAck {
            index,
            value,
            checksum,
        } => vec![11, index.into(), value.to_bits().into(), checksum.into()],
        Message::ParamRefused { index, reason } => vec![12, index.into(), reason.code().into()],
    }
}

fn assert_same(a: &Message, b: &Message) {
    assert_eq!(fields(a), fields(b), "{a:?} != {b:?}");
}

fn frame(msg: &Message) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME_LEN];
    encode(msg, &mut buf).unwrap().to_vec()
}

fn decode_all<const N: usize>(bytes: &[u8]) -> Vec<Result<Message, LinkError>> {
    Decoder::<N>::new().push_slice(bytes).collect()
}

fn decode(bytes: &[u8]) -> Vec<Result<Message, LinkError>> {
    decode_all::<MAX_DECODED_LEN>(bytes)
}

/// A frame built from raw decoded bytes (payload ++ crc), to forge what `encode` never sends.
fn raw_frame(decoded: &[u8]) -> Vec<u8> {
    let mut buf = [0u8; 64];
    frame_decoded(decoded, &mut buf).unwrap().to_vec()
}

fn with_crc(payload: &[u8]) -> Vec<u8> {
    let mut v = payload.to_vec();
    v.extend_from_slice(&crc16_reference(payload).to_le_bytes());
    v
}

/// Positions of the COBS code bytes of a frame body (frames here are < 254 bytes).
fn code_positions(body: &[u8]) -> Vec<usize> {
    let mut positions = Vec::new();
    let mut p = 0;
    while p < body.len() {
        positions.push(p);
        p += usize::from(body[p]);
    }
    positions
}

const CONTROLLERS: [ControllerId; 4] = [
    ControllerId::Fuzzy,
    ControllerId::Lqr,
    ControllerId::Dilqr,
    ControllerId::Ccpid,
];

/// One message of every kind with extreme values; the `match` fails to compile when a
/// variant is added, so that the samples (and `MESSAGE_KINDS`) are revisited.
fn samples() -> Vec<Message> {
    let nan_payload = f32::from_bits(0x7FC0_1234);
    let all = vec![
        Message::Hello {
            protocol_version: u16::MAX,
            controller: ControllerId::Ccpid,
            period_us: u32::MAX,
        },
        Message::Measurement {
            seq: u32::MAX,
            time_us: u64::MAX,
            counts: [i32::MIN, i32::MAX],
            reference: [f32::NAN, -f32::NAN],
            reference_rate: [f32::INFINITY, f32::NEG_INFINITY],
        },
        Message::Command {
            seq: 0,
            u: [nan_payload, -0.0],
            faults: Faults::from_bits(0xFF),
            angle: [f32::NAN, f32::NEG_INFINITY],
        },
        Message::Stop {
            reason: StopReason::from_code(u8::MAX),
        },
        Message::Arm {
            protocol_version: u16::MAX,
            controller: ControllerId::Fuzzy,
            period_us: 0,
            config_checksum: u32::MAX,
        },
        Message::Disarm,
        Message::CheckPulse {
            motor: u8::MAX,
            command: f32::NEG_INFINITY,
        },
        Message::Status {
            state: ArmState::Checking,
            reason: StatusReason::from_code(u8::MAX),
            valid_readings: u16::MAX,
        },
        Message::ParamList { index: u8::MAX },
        Message::ParamInfo {
            index: 0,
            name: *b"own0.kp\0\0\0\0\0\0\0\0\0",
            unit: [0xFF; PARAM_UNIT_LEN],
            min: f32::NEG_INFINITY,
            max: nan_payload,
            value: -0.0,
            live: true,
        },
        Message::ParamSet {
            index: 3,
            value: f32::NAN,
        },
        Message::ParamAck {
            index: u8::MAX,
            value: f32::MIN,
            checksum: u32::MAX,
        },
        Message::ParamRefused {
            index: 0,
            reason: ParamRefusal::from_code(u8::MAX),
        },
    ];
    for m in &all {
        match m {
            Message::Hello { .. }
            | Message::Measurement { .. }
            | Message::Command { .. }
            | Message::Stop { .. }
            | Message::Arm { .. }
            | Message::Disarm
            | Message::Status { .. }
            | Message::CheckPulse { .. }
            | Message::ParamList { .. }
            | Message::ParamInfo { .. }
            | Message::ParamSet { .. }
            | Message::ParamAck { .. }
            | Message::ParamRefused { .. } => {}
        }
    }
    all
}

/// The longest encoding each message kind can have.
fn worst_cases() -> Vec<Message> {
    vec![
        Message::Hello {
            protocol_version: u16::MAX,
            controller: ControllerId::Ccpid,
            period_us: u32::MAX,
        },
        Message::Measurement {
            seq: u32::MAX,
            time_us: u64::MAX,
            counts: [i32::MIN, i32::MIN],
            reference: [1.0; 2],
            reference_rate: [1.0; 2],
        },
        Message::Command {
            seq: u32::MAX,
            u: [1.0; 2],
            faults: Faults::from_bits(0xFF),
            angle: [1.0; 2],
        },
        Message::Stop {
            reason: StopReason::from_code(0xFF),
        },
        Message::Arm {
            protocol_version: u16::MAX,
            controller: ControllerId::Ccpid,
            period_us: u32::MAX,
            config_checksum: u32::MAX,
        },
        Message::Disarm,
        Message::Status {
            state: ArmState::Failsafe,
            reason: StatusReason::from_code(0xFF),
            valid_readings: u16::MAX,
        },
        Message::CheckPulse {
            motor: u8::MAX,
            command: 1.0,
        },
        Message::ParamList { index: u8::MAX },
        Message::ParamInfo {
            index: u8::MAX,
            name: [0xFF; PARAM_NAME_LEN],
            unit: [0xFF; PARAM_UNIT_LEN],
            min: 1.0,
            max: 1.0,
            value: 1.0,
            live: true,
        },
        Message::ParamSet {
            index: u8::MAX,
            value: 1.0,
        },
        Message::ParamAck {
            index: u8::MAX,
            value: 1.0,
            checksum: u32::MAX,
        },
        Message::ParamRefused {
            index: u8::MAX,
            reason: ParamRefusal::from_code(0xFF),
        },
    ]
}

// ---------------------------------------------------------------------------------------------
// Wire format

#[test]
fn crc_is_crc16_ibm_3740() {
    // Catalogue check value of CRC-16/IBM-3740 (CCITT-FALSE).
    assert_eq!(crc16_reference(b"123456789"), 0x29B1);
    assert_eq!(frame::crc16(b"123456789"), 0x29B1);
}

#[test]
fn cobs_matches_textbook_vectors() {
    // Examples from the COBS paper / Wikipedia.
    assert_eq!(raw_frame(&[0x00]), [0x01, 0x01, 0x00]);
    assert_eq!(
        raw_frame(&[0x11, 0x22, 0x00, 0x33]),
        [0x03, 0x11, 0x22, 0x02, 0x33, 0x00]
    );
    assert_eq!(
        raw_frame(&[0x11, 0x00, 0x00, 0x00]),
        [0x02, 0x11, 0x01, 0x01, 0x01, 0x00]
    );
}

#[test]
fn frames_match_hand_written_postcard_bytes() {
    let cases: [(Message, &[u8]); 9] = [
        (
            Message::Hello {
                protocol_version: 1,
                controller: ControllerId::Lqr,
                period_us: 10_000,
            },
            // tag 0, varint 1, variant 1, varint 10000 = 0x2710 -> 0x90 0x4E
            &[0x00, 0x01, 0x01, 0x90, 0x4E],
        ),
        (
            Message::Measurement {
                seq: 300,
                time_us: 1,
                counts: [-1, 64],
                reference: [1.0, -0.5],
                reference_rate: [0.0, f32::INFINITY],
            },
            // tag 1, 300 -> AC 02, 1, zigzag(-1)=1, zigzag(64)=128 -> 80 01, f32 little-endian
            &[
                0x01, 0xAC, 0x02, 0x01, 0x01, 0x80, 0x01, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00,
                0xBF, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x7F,
            ],
        ),
        (
            Message::Command {
                seq: 5,
                u: [2.0, -2.0],
                faults: Faults::SATURATED | Faults::LINK,
                angle: [0.5, -1.0],
            },
            // tag 2, seq 5, u as f32, faults 0x12, then the angles as f32
            &[
                0x02, 0x05, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0xC0, 0x12, 0x00, 0x00, 0x00,
                0x3F, 0x00, 0x00, 0x80, 0xBF,
            ],
        ),
        (
            Message::ParamAck {
                index: 2,
                value: 1.0,
                checksum: 300,
            },
            // tag 11, index as a raw byte, f32 little-endian, checksum varint 300 -> AC 02
            &[0x0B, 0x02, 0x00, 0x00, 0x80, 0x3F, 0xAC, 0x02],
        ),
        (
            Message::ParamInfo {
                index: 1,
                name: *b"kp\0\0\0\0\0\0\0\0\0\0\0\0\0\0",
                unit: *b"s\0\0\0\0\0\0\0",
                min: 0.0,
                max: 2.0,
                value: 1.0,
                live: true,
            },
            // tag 9, index, 16 name bytes and 8 unit bytes without a length, 3 f32, bool 1
            &[
                0x09, 0x01, b'k', b'p', 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, b's', 0, 0, 0, 0,
                0, 0, 0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x80, 0x3F,
                0x01,
            ],
        ),
        (
            Message::Stop {
                reason: StopReason::PROTOCOL,
            },
            &[0x03, 0x03],
        ),
        (
            Message::Arm {
                protocol_version: 2,
                controller: ControllerId::Dilqr,
                period_us: 1_000,
                config_checksum: 0x0102_0304,
            },
            // tag 4, varint 2, variant 2, 1000 -> E8 07, 0x01020304 -> 84 86 88 08
            &[0x04, 0x02, 0x02, 0xE8, 0x07, 0x84, 0x86, 0x88, 0x08],
        ),
        (Message::Disarm, &[0x05]),
        (
            Message::Status {
                state: ArmState::Armed,
                reason: StatusReason::NONE,
                valid_readings: 200,
            },
            // tag 6, variant 1, code 0, 200 -> C8 01
            &[0x06, 0x01, 0x00, 0xC8, 0x01],
        ),
    ];
    for (msg, payload) in cases {
        assert_eq!(frame(&msg), frame_reference(payload), "{msg:?}");
    }
}

#[test]
fn max_lengths_are_tight() {
    let payload_len = |m: &Message| frame(m).len() - 2 - CRC_LEN; // one COBS code byte, one delimiter
    let longest = worst_cases().iter().map(payload_len).max().unwrap();
    assert_eq!(longest, MAX_PAYLOAD_LEN);
    // Measurement: tag 1 + seq 5 + time 10 + counts 2×5 + four f32 = 42.
    assert_eq!(MAX_PAYLOAD_LEN, 42);
    assert_eq!(MAX_FRAME_LEN, MAX_PAYLOAD_LEN + CRC_LEN + 2);
    for m in worst_cases() {
        let f = frame(&m);
        assert!(f.len() <= MAX_FRAME_LEN);
        // One byte short of the frame fails cleanly.
        let mut short = vec![0u8; f.len() - 1];
        assert_eq!(encode(&m, &mut short), Err(LinkError::BufferTooSmall));
        // The smallest decoder takes the longest frame.
        assert_same(&decode(&f)[0].unwrap(), &m);
    }
}

#[test]
fn parameter_frames_have_their_documented_sizes() {
    // docs/architecture.md §The link protocol.
    let info = Message::ParamInfo {
        index: 0,
        name: [0; PARAM_NAME_LEN],
        unit: [0; PARAM_UNIT_LEN],
        min: 0.0,
        max: 0.0,
        value: 0.0,
        live: false,
    };
    let ack = |checksum| Message::ParamAck {
        index: 0,
        value: 0.0,
        checksum,
    };
    let sizes = [
        (Message::ParamList { index: 0 }, 6),
        (info, 43),
        (
            Message::ParamSet {
                index: 0,
                value: 0.0,
            },
            10,
        ),
        (ack(0), 11),
        (ack(u32::MAX), 15),
        (
            Message::ParamRefused {
                index: 0,
                reason: ParamRefusal::OUT_OF_RANGE,
            },
            7,
        ),
        (
            Message::CheckPulse {
                motor: 0,
                command: 0.0,
            },
            10,
        ),
    ];
    for (msg, len) in sizes {
        assert_eq!(frame(&msg).len(), len, "{msg:?}");
    }
}

#[test]
fn message_kinds_is_the_variant_count() {
    let mut tags: Vec<u8> = samples()
        .iter()
        .map(|m| cobs_decode_first_byte(&frame(m)))
        .collect();
    tags.sort_unstable();
    assert_eq!(tags, (0..MESSAGE_KINDS as u8).collect::<Vec<_>>());
    // The first index past the enum is not a message (so none hides beyond MESSAGE_KINDS).
    assert!(
        postcard::from_bytes::<Message>(&[MESSAGE_KINDS as u8, 0, 0, 0, 0, 0, 0, 0, 0]).is_err()
    );
}

/// The first payload byte (the variant index) of an encoded frame.
fn cobs_decode_first_byte(frame: &[u8]) -> u8 {
    // The first code byte is followed by the first data byte unless the payload starts with 0.
    if frame[0] == 1 { 0 } else { frame[1] }
}

// ---------------------------------------------------------------------------------------------
// Round trips and errors

#[test]
fn every_kind_round_trips_with_extreme_values() {
    let more = [
        Message::Measurement {
            seq: 0,
            time_us: 0,
            counts: [0, -1],
            reference: [f32::MIN_POSITIVE / 2.0, f32::MAX],
            reference_rate: [-0.0, f32::MIN],
        },
        Message::Hello {
            protocol_version: PROTOCOL_VERSION,
            controller: ControllerId::Fuzzy,
            period_us: 0,
        },
    ];
    let hellos = CONTROLLERS.map(|controller| Message::Hello {
        protocol_version: 0,
        controller,
        period_us: 1,
    });
    for m in samples().iter().chain(&more).chain(&hellos) {
        let results = decode(&frame(m));
        assert_eq!(results.len(), 1);
        assert_same(results[0].as_ref().unwrap(), m);
    }
}

#[test]
fn bad_crc_is_rejected() {
    for m in samples() {
        let mut f = frame(&m);
        let body_len = f.len() - 1;
        let codes = code_positions(&f[..body_len]);
        // Every data byte whose flip keeps it non-zero, both low and high bit.
        for byte in (0..body_len).filter(|i| !codes.contains(i)) {
            for bit in [0, 7] {
                f[byte] ^= 1 << bit;
                if f[byte] != 0 {
                    assert_eq!(decode(&f), [Err(LinkError::BadCrc)], "{m:?} byte {byte}");
                }
                f[byte] ^= 1 << bit;
            }
        }
    }
}

#[test]
fn unknown_message_type_is_named() {
    // The first index past the last variant (`ParamRefused`, 12).
    assert_eq!(
        decode(&raw_frame(&with_crc(&[0x0D, 0x00]))),
        [Err(LinkError::UnknownMessage { tag: 13 })]
    );
    // Two-byte varint index 200.
    assert_eq!(
        decode(&raw_frame(&with_crc(&[0xC8, 0x01, 0x00]))),
        [Err(LinkError::UnknownMessage { tag: 200 })]
    );
}

#[test]
fn malformed_payloads_are_rejected() {
    let hello = [0x00, 0x01, 0x01, 0x90, 0x4E];
    assert!(decode(&raw_frame(&with_crc(&hello)))[0].is_ok());
    // ControllerId 4 does not exist.
    assert_eq!(
        decode(&raw_frame(&with_crc(&[0x00, 0x01, 0x04, 0x01]))),
        [Err(LinkError::Malformed)]
    );
    // Trailing byte, missing byte, over-long varint.
    assert_eq!(
        decode(&raw_frame(&with_crc(&[&hello[..], &[7]].concat()))),
        [Err(LinkError::Malformed)]
    );
    assert_eq!(
        decode(&raw_frame(&with_crc(&hello[..4]))),
        [Err(LinkError::Malformed)]
    );
    assert_eq!(
        decode(&raw_frame(&with_crc(&[
            0x03 | 0x80,
            0x80,
            0x80,
            0x80,
            0x80,
            0x80,
            0x01
        ]))),
        [Err(LinkError::Malformed)]
    );
}

#[test]
fn short_and_cut_frames_are_truncated() {
    // Too short for a tag and a CRC.
    assert_eq!(
        decode(&raw_frame(&[0x12, 0x34])),
        [Err(LinkError::Truncated)]
    );
    assert_eq!(decode(&raw_frame(&[0x12])), [Err(LinkError::Truncated)]);
    // A delimiter inside a COBS group: code 5 announces four data bytes, two arrive.
    assert_eq!(
        decode(&[0x05, 0x03, 0x07, 0x00]),
        [Err(LinkError::Truncated)]
    );
}

#[test]
fn empty_frames_yield_nothing() {
    assert!(decode(&[0, 0, 0]).is_empty());
    let stop = Message::Stop {
        reason: StopReason::DONE,
    };
    let stream = [&[0u8, 0][..], &frame(&stop), &[0]].concat();
    let results = decode(&stream);
    assert_eq!(results.len(), 1);
    assert_same(results[0].as_ref().unwrap(), &stop);
}

#[test]
fn oversized_frame_is_reported_once_and_skipped() {
    let small = Message::Stop {
        reason: StopReason::TIMEOUT,
    };
    let big = samples()[1];
    let stream = [frame(&big), frame(&small)].concat();
    let results = decode_all::<8>(&stream);
    assert_eq!(results.len(), 2);
    assert_eq!(results[0], Err(LinkError::Oversized));
    assert_same(results[1].as_ref().unwrap(), &small);
    // The error comes when the buffer overflows, not at the delimiter.
    let mut decoder = Decoder::<8>::new();
    let big_frame = frame(&big);
    let at = big_frame
        .iter()
        .position(|&b| decoder.push(b).is_some())
        .unwrap();
    assert!(at < big_frame.len() - 1);
}

#[test]
fn push_slice_is_lazy_and_matches_push() {
    let a = Message::Stop {
        reason: StopReason::DONE,
    };
    let b = samples()[2];
    let stream = [frame(&a), frame(&b)].concat();
    let mut decoder = FrameDecoder::new();
    let mut frames = decoder.push_slice(&stream);
    assert_same(&frames.next().unwrap().unwrap(), &a);
    assert_eq!(frames.remainder(), frame(&b));
    let mut one_by_one = FrameDecoder::new();
    let pushed: Vec<_> = stream.iter().filter_map(|&x| one_by_one.push(x)).collect();
    assert_eq!(pushed.len(), 2);
    assert_same(pushed[1].as_ref().unwrap(), &b);
}

#[test]
fn leading_delimiter_recovers_from_a_partial_frame() {
    // Bytes of a frame whose delimiter was lost merge with the next frame; a delimiter sent
    // first (e.g. by the host on connect) flushes them.
    let m = samples()[0];
    let partial = &frame(&samples()[1])[..10];
    let results = decode(&[partial, &[DELIMITER], &frame(&m)].concat());
    assert_eq!(results.len(), 2);
    assert!(results[0].is_err());
    assert_same(results[1].as_ref().unwrap(), &m);
}

#[test]
fn sequence_check_finds_gaps_and_wraps() {
    let mut check = SequenceCheck::new();
    assert_eq!(check.expected(), None);
    assert_eq!(check.check(u32::MAX - 1), Ok(()));
    assert_eq!(check.check(u32::MAX), Ok(()));
    assert_eq!(check.check(0), Ok(()));
    assert_eq!(
        check.check(3),
        Err(LinkError::SequenceGap {
            expected: 1,
            received: 3
        })
    );
    // Resynchronised on 3: one gap, one error.
    assert_eq!(check.check(4), Ok(()));
    assert_eq!(
        check.check(4),
        Err(LinkError::SequenceGap {
            expected: 5,
            received: 4
        })
    );
    check.reset();
    assert_eq!(check.check(100), Ok(()));
    assert_eq!(check.expected(), Some(101));
}

#[test]
fn faults_are_bit_flags() {
    let f = Faults::SATURATED | Faults::OVERRUN;
    assert_eq!(f.bits(), 0b110);
    assert!(f.contains(Faults::SATURATED) && !f.contains(Faults::INPUT));
    assert!(Faults::NONE.is_empty() && Faults::default().is_empty());
    let all = [
        Faults::INPUT,
        Faults::SATURATED,
        Faults::OVERRUN,
        Faults::SEQUENCE,
        Faults::LINK,
    ];
    let union = all.iter().fold(Faults::NONE, |acc, &x| acc | x);
    assert_eq!(union.bits().count_ones(), all.len() as u32, "flags overlap");
    let mut g = Faults::NONE;
    g |= Faults::LINK;
    assert_eq!(g, Faults::LINK);
}

// ---------------------------------------------------------------------------------------------
// Property tests

fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        any::<u32>().prop_map(f32::from_bits),
        Just(0.0),
        Just(f32::NAN),
        Just(f32::INFINITY),
        (-4i8..4).prop_map(|k| f32::from(k) * 0.5),
    ]
}

fn any_u32() -> impl Strategy<Value = u32> {
    prop_oneof![any::<u32>(), 0u32..300, Just(u32::MAX)]
}

fn any_message() -> impl Strategy<Value = Message> {
    let f2 = || [any_f32(), any_f32()];
    prop_oneof![
        (
            any::<u16>(),
            prop::sample::select(&CONTROLLERS[..]),
            any_u32()
        )
            .prop_map(|(protocol_version, controller, period_us)| Message::Hello {
                protocol_version,
                controller,
                period_us
            }),
        (
            any_u32(),
            prop_oneof![any::<u64>(), 0u64..1000],
            [
                prop_oneof![any::<i32>(), -100i32..100],
                prop_oneof![any::<i32>(), -100i32..100]
            ],
            f2(),
            f2()
        )
            .prop_map(|(seq, time_us, counts, reference, reference_rate)| {
                Message::Measurement {
                    seq,
                    time_us,
                    counts,
                    reference,
                    reference_rate,
                }
            }),
        (any_u32(), f2(), any::<u8>(), f2()).prop_map(|(seq, u, faults, angle)| {
            Message::Command {
                seq,
                u,
                faults: Faults::from_bits(faults),
                angle,
            }
        }),
        any::<u8>().prop_map(|r| Message::Stop {
            reason: StopReason::from_code(r)
        }),
        (
            any::<u16>(),
            prop::sample::select(&CONTROLLERS[..]),
            any_u32(),
            any_u32()
        )
            .prop_map(
                |(protocol_version, controller, period_us, config_checksum)| Message::Arm {
                    protocol_version,
                    controller,
                    period_us,
                    config_checksum
                }
            ),
        Just(Message::Disarm),
        (any::<u8>(), any::<f32>())
            .prop_map(|(motor, command)| Message::CheckPulse { motor, command }),
        any::<u8>().prop_map(|index| Message::ParamList { index }),
        (
            any::<u8>(),
            any::<[u8; PARAM_NAME_LEN]>(),
            any::<[u8; PARAM_UNIT_LEN]>(),
            any::<[f32; 3]>(),
            any::<bool>()
        )
            .prop_map(|(index, name, unit, [min, max, value], live)| {
                Message::ParamInfo {
                    index,
                    name,
                    unit,
                    min,
                    max,
                    value,
                    live,
                }
            }),
        (any::<u8>(), any::<f32>()).prop_map(|(index, value)| Message::ParamSet { index, value }),
        (any::<u8>(), any::<f32>(), any_u32()).prop_map(|(index, value, checksum)| {
            Message::ParamAck {
                index,
                value,
                checksum,
            }
        }),
        (any::<u8>(), any::<u8>()).prop_map(|(index, reason)| Message::ParamRefused {
            index,
            reason: ParamRefusal::from_code(reason)
        }),
        (
            prop::sample::select(
                &[
                    ArmState::Disarmed,
                    ArmState::Armed,
                    ArmState::Failsafe,
                    ArmState::Checking
                ][..]
            ),
            any::<u8>(),
            any::<u16>()
        )
            .prop_map(|(state, reason, valid_readings)| Message::Status {
                state,
                reason: StatusReason::from_code(reason),
                valid_readings
            }),
    ]
}

/// Textbook COBS decoder of one frame body (no delimiter); `None` if it is not valid COBS.
fn cobs_decode_reference(body: &[u8]) -> Option<Vec<u8>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < body.len() {
        let code = usize::from(body[i]);
        if code == 0 || i + code > body.len() {
            return None;
        }
        out.extend_from_slice(&body[i + 1..i + code]);
        i += code;
        if code < 0xFF && i < body.len() {
            out.push(0);
        }
    }
    Some(out)
}

/// Cases per fuzz property: `TWINROTOR_FUZZ_CASES` if set (e.g. `1000000`), else 10 000 (the
/// default `cargo test` run and CI); see `docs/testing.md`.
fn fuzz_config() -> ProptestConfig {
    let cases = std::env::var("TWINROTOR_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A stream of valid frames, frames with one corrupted byte, and garbage, in any order.
fn any_mixed_stream() -> impl Strategy<Value = Vec<u8>> {
    let piece = prop_oneof![
        any_message().prop_map(|m| frame(&m)),
        (any_message(), any::<prop::sample::Index>(), 1u8..=255).prop_map(|(m, at, xor)| {
            let mut f = frame(&m);
            let i = at.index(f.len());
            f[i] ^= xor;
            f
        }),
        prop::collection::vec(prop_oneof![any::<u8>(), 0u8..6, Just(0xFF)], 0..40),
    ];
    prop::collection::vec(piece, 0..12).prop_map(|pieces| pieces.concat())
}

/// Byte streams rich in what matters to COBS: delimiters and small code bytes.
fn any_stream() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(prop_oneof![any::<u8>(), 0u8..6, Just(0xFF)], 0..400)
}

/// What one single-bit flip at `byte` of `body` (a frame without its delimiter) can do.
#[derive(Debug, PartialEq)]
enum Flip {
    /// A data byte changed: a single-bit error of the decoded frame.
    Data,
    /// A data byte became the delimiter: the frame splits inside a COBS group.
    DataToDelimiter,
    /// A code byte changed: the zeros move.
    Code,
    /// A code byte became the delimiter: the frame splits at a group boundary.
    CodeToDelimiter,
}

fn classify(body: &[u8], byte: usize, bit: u8) -> Flip {
    let to_zero = body[byte] ^ (1 << bit) == 0;
    match (code_positions(body).contains(&byte), to_zero) {
        (false, false) => Flip::Data,
        (false, true) => Flip::DataToDelimiter,
        (true, false) => Flip::Code,
        (true, true) => Flip::CodeToDelimiter,
    }
}

/// Decode `corrupted ++ next_frame` and check what is guaranteed; returns the kind of flip and
/// how many messages came out of the corrupted part (0 unless the CRC was fooled).
fn check_flip(original: &[u8], byte: usize, bit: u8, next: &Message) -> (Flip, usize) {
    let body = &original[..original.len() - 1];
    let mut corrupted = original.to_vec();
    corrupted[byte] ^= 1 << bit;
    let results = decode(&[corrupted, frame(next)].concat());
    // Resync: the next clean frame always decodes.
    let (last, from_corrupted) = results.split_last().unwrap();
    assert_same(last.as_ref().unwrap(), next);
    let accepted = from_corrupted.iter().filter(|r| r.is_ok()).count();
    let flip = classify(body, byte, bit);
    match flip {
        // CRC-16 detects every single-bit error of the decoded frame.
        Flip::Data => assert!(
            matches!(from_corrupted, [Err(LinkError::BadCrc)]),
            "{from_corrupted:?}"
        ),
        // The part before the flip ends inside a COBS group.
        Flip::DataToDelimiter => {
            assert_eq!(from_corrupted.first(), Some(&Err(LinkError::Truncated)))
        }
        // The part before the flip is a strict prefix of the frame: CRC or postcard rejects it.
        Flip::CodeToDelimiter if byte > 0 => assert!(from_corrupted.first().unwrap().is_err()),
        Flip::Code | Flip::CodeToDelimiter => {}
    }
    assert!(from_corrupted.len() <= 2);
    (flip, accepted)
}

proptest! {
    #![proptest_config(fuzz_config())]
    /// Fuzz: whatever the bytes, every message the decoder yields came from a frame whose
    /// decoded bytes (by a textbook COBS decoder) end in the right CRC of the rest, and that
    /// rest is the message's postcard encoding.
    #[test]
    fn fuzz_decoded_frames_carry_a_good_crc(stream in any_mixed_stream()) {
        for body in stream.split(|&b| b == DELIMITER) {
            let results = decode(&[body, &[DELIMITER]].concat());
            for m in results.iter().filter_map(|r| r.as_ref().ok()) {
                let decoded = cobs_decode_reference(body);
                prop_assert!(decoded.is_some(), "accepted invalid COBS {:?}", body);
                let decoded = decoded.unwrap();
                prop_assert!(decoded.len() >= 2);
                let (payload, crc) = decoded.split_at(decoded.len() - 2);
                prop_assert_eq!(crc, &crc16_reference(payload).to_le_bytes()[..], "bad CRC accepted");
                let back: Message = postcard::from_bytes(payload).unwrap();
                prop_assert_eq!(fields(&back), fields(m));
            }
        }
    }

    #[test]
    fn fuzz_arbitrary_bytes_never_panic_and_resync(garbage in any_stream(), m in any_message()) {
        arbitrary_bytes_never_panic_and_resync(&garbage, &m)?;
    }
}

/// At most one result per delimiter, plus one per overflow; push and push_slice agree; a good
/// frame after a delimiter decodes whatever came before.
fn arbitrary_bytes_never_panic_and_resync(
    garbage: &[u8],
    m: &Message,
) -> Result<(), proptest::test_runner::TestCaseError> {
    let small = decode_all::<8>(garbage);
    let full = decode(garbage);
    let delimiters = garbage.iter().filter(|&&b| b == 0).count();
    for results in [&small, &full] {
        let oversized = results
            .iter()
            .filter(|r| **r == Err(LinkError::Oversized))
            .count();
        prop_assert!(results.len() <= delimiters + oversized);
    }
    let mut decoder = FrameDecoder::new();
    let pushed: Vec<_> = garbage.iter().filter_map(|&b| decoder.push(b)).collect();
    prop_assert_eq!(pushed.len(), full.len());
    for (a, b) in pushed.iter().zip(&full) {
        prop_assert_eq!(
            a.as_ref().map(fields).map_err(|e| *e),
            b.as_ref().map(fields).map_err(|e| *e)
        );
    }
    let stream = [garbage, &[DELIMITER], &frame(m)].concat();
    let results = decode(&stream);
    assert_same(results.last().unwrap().as_ref().unwrap(), m);
    Ok(())
}

proptest! {
    #[test]
    fn any_message_round_trips(m in any_message()) {
        let f = frame(&m);
        prop_assert!(f.len() <= MAX_FRAME_LEN);
        prop_assert_eq!(&f[..], &frame_reference(postcard::to_slice(&m, &mut [0; 64]).unwrap())[..]);
        let results = decode(&f);
        prop_assert_eq!(results.len(), 1);
        assert_same(results[0].as_ref().unwrap(), &m);
    }

    #[test]
    fn concatenated_frames_round_trip(ms in prop::collection::vec(any_message(), 0..20)) {
        let stream: Vec<u8> = ms.iter().flat_map(frame).collect();
        let results = decode(&stream);
        prop_assert_eq!(results.len(), ms.len());
        for (r, m) in results.iter().zip(&ms) {
            assert_same(r.as_ref().unwrap(), m);
        }
    }

    #[test]
    fn truncated_frame_then_good_frame(a in any_message(), b in any_message(), cut in any::<prop::sample::Index>()) {
        // The tail of `a` is lost, its delimiter arrives.
        let fa = frame(&a);
        let kept = 1 + cut.index(fa.len() - 2); // 1 ..= body length - 1
        let stream = [&fa[..kept], &[DELIMITER], &frame(&b)[..]].concat();
        let results = decode(&stream);
        prop_assert_eq!(results.len(), 2);
        prop_assert!(results[0].is_err());
        assert_same(results[1].as_ref().unwrap(), &b);
    }

    #[test]
    fn oversized_garbage_then_good_frame(garbage in prop::collection::vec(1u8..=255, 2 * MAX_DECODED_LEN + 2..300), m in any_message()) {
        let stream = [garbage, vec![DELIMITER], frame(&m)].concat();
        let results = decode(&stream);
        prop_assert_eq!(results.len(), 2);
        prop_assert_eq!(results[0].err(), Some(LinkError::Oversized));
        assert_same(results[1].as_ref().unwrap(), &m);
    }

    #[test]
    fn single_bit_flips_are_caught(m in any_message(), next in any_message()) {
        let f = frame(&m);
        for byte in 0..f.len() - 1 {
            for bit in 0..8 {
                let _ = check_flip(&f, byte, bit, &next);
            }
        }
        // A flipped delimiter merges the frame into the next: the decoder survives and the
        // frame after that decodes.
        let mut merged = f.clone();
        *merged.last_mut().unwrap() ^= 1;
        let results = decode(&[merged, frame(&next), frame(&next)].concat());
        assert_same(results.last().unwrap().as_ref().unwrap(), &next);
    }
}

/// Measured, not guaranteed: every single-bit flip of a fixed pseudo-random sample of frames is
/// rejected, code-byte flips and split tails (the cases the CRC does not cover with certainty)
/// included.
#[test]
fn no_flip_fools_the_crc_in_a_fixed_sample() {
    let mut runner = TestRunner::deterministic();
    let strategy = any_message();
    let next = Message::Stop {
        reason: StopReason::DONE,
    };
    let (mut flips, mut uncovered, mut accepted) = (0usize, 0usize, 0usize);
    for _ in 0..frames_in_flip_sample() {
        let m = strategy.new_tree(&mut runner).unwrap().current();
        let f = frame(&m);
        for byte in 0..f.len() - 1 {
            for bit in 0..8 {
                let (flip, n) = check_flip(&f, byte, bit, &next);
                flips += 1;
                uncovered += usize::from(flip != Flip::Data);
                accepted += n;
            }
        }
    }
    std::eprintln!(
        "{flips} single-bit flips, {uncovered} not covered by the CRC guarantee, {accepted} accepted"
    );
    assert!(flips > 300_000);
    assert_eq!(accepted, 0, "{accepted} of {flips} flipped frames accepted");
}

/// 3 000 frames; `LINK_FLIP_FRAMES` overrides it for a longer measurement.
fn frames_in_flip_sample() -> usize {
    std::env::var("LINK_FLIP_FRAMES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3_000)
}
