//! The firmware runtime (`twinrotor-runtime`) on the host: the prediction that a PIL or HIL run
//! must equal bit for bit, and what `run --sensor encoder` runs.
//!
//! It is the boards' own session code: the counts of each measurement go through
//! `LinkSensor` (16-bit wrap, unwrap, scaling, rate filter), `ControlLoop` checks the reading
//! and steps the controller (built as the firmware builds it), and the session derives the
//! fault flags, all driven by the boards' event-driven session driver
//! (`twinrotor_runtime::Driver`). Only the transport is missing: frames are handed over in
//! memory.

use twinrotor_core::{Command, Controller, Measurement, Reference};
use twinrotor_link::{ControllerId, Message};
use twinrotor_link::{FrameDecoder, LinkError, MAX_FRAME_LEN, encode};
use twinrotor_runtime::{
    Arithmetic, ArmingConfig, Driver, Exit, Handshake, LatchCounts, LinkSensor, NoMotors, Rig,
    Session,
};

use super::error::PilError;
use super::lockstep::{Answer, Hello, Status, Target};
use crate::controllers::ControllerPlant as _;
use crate::controllers::{self, ControllerError, Tunable};
use crate::scenario::PlantDefaults as _;
use crate::scenario::PlantKind;
use twinrotor_runtime::params::{Apply, ParamTable, Refusal};

/// The firmware's constants of a plant's paper rig (what the firmware compiles when no
/// `TWINROTOR_RIG` is given).
pub fn firmware_rig(plant: PlantKind) -> Rig {
    runtime_rig(&crate::rig::paper(plant))
}

/// The firmware's constants of `rig`, as its build script generates them.
pub fn runtime_rig(rig: &twinrotor_rig::Rig) -> Rig {
    rig.firmware_constants()
}

/// The configuration checksum of the firmware built for `kind` in `arith` from rig file
/// `rig`, under its parameter table: its constants, its number format, and for the DILQRC the
/// gains its build script designs at the rig's period (the host designs the same, bit for
/// bit).
pub fn build_checksum(
    kind: ControllerId,
    arith: Arithmetic,
    rig: &twinrotor_rig::Rig,
) -> Result<u32, PilError> {
    checksum_of(kind, arith, &runtime_rig(rig), || {
        controllers::dilqr_config(rig, rig.control.period_s).map(|c| c.planes)
    })
}

/// The arming checksum of the firmware built for `kind` in `arith` from rig file `rig`
/// before any parameter change: its parameter table's (which continues
/// [`build_checksum`]), or the build's for a controller without a table.
pub fn config_checksum(
    kind: ControllerId,
    arith: Arithmetic,
    rig: &twinrotor_rig::Rig,
) -> Result<u32, PilError> {
    let base = build_checksum(kind, arith, rig)?;
    let (_, table) = controllers::build_tunable(kind, arith, rig, rig.control.period_s, base)?;
    Ok(table.map_or(base, |table| table.checksum()))
}

/// The checksum of runtime constants `rig` in `arith` with the DILQRC planes from `planes`
/// (called for the DILQRC only).
fn checksum_of(
    kind: ControllerId,
    arith: Arithmetic,
    rig: &Rig,
    planes: impl FnOnce() -> Result<[twinrotor_core::dilqr::PlaneGains; 2], ControllerError>,
) -> Result<u32, PilError> {
    Ok(match kind {
        ControllerId::Dilqr => twinrotor_runtime::dilqr_config_checksum(rig, &planes()?, arith),
        ControllerId::Fuzzy | ControllerId::Lqr | ControllerId::Ccpid => {
            twinrotor_runtime::config_checksum(rig, arith)
        }
    })
}

/// What the host sends in `Arm` for the firmware built for `kind` in `arith` from rig file
/// `rig`.
pub fn handshake(
    kind: ControllerId,
    arith: Arithmetic,
    rig: &twinrotor_rig::Rig,
) -> Result<Handshake, PilError> {
    Ok(Handshake::new(
        kind,
        runtime_rig(rig).period_us(),
        config_checksum(kind, arith, rig)?,
    ))
}

/// A boxed controller as a `Controller` value.
struct Boxed(Box<dyn Tunable>);

/// How the session applies a changed table to the boxed controller.
fn apply_boxed(controller: &mut Boxed, table: &ParamTable) -> Result<(), Refusal> {
    controller.0.apply(table)
}

impl Controller for Boxed {
    fn step(&mut self, reference: &Reference, measurement: &Measurement) -> Command {
        self.0.step(reference, measurement)
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn period(&self) -> f32 {
        self.0.period()
    }
    fn rejection(&self) -> Option<twinrotor_core::Rejection> {
        self.0.rejection()
    }
    fn latched(&self) -> Option<twinrotor_core::Rejection> {
        self.0.latched()
    }
}

/// The firmware runtime on the host, as a lockstep [`Target`]: the boards' session driver
/// fed the encoded frames a board would receive, its answers decoded from the bytes it sends.
pub struct HostRuntime {
    driver: Driver<LinkSensor, Boxed, NoMotors>,
    /// The bytes the driver sent since the last call.
    out: Vec<u8>,
}

impl HostRuntime {
    /// The runtime as the firmware built for `kind` (on the paper's rig) runs it.
    pub fn new(kind: ControllerId) -> Result<Self, PilError> {
        Self::for_rig(kind, &crate::rig::paper(kind.plant()))
    }

    /// The runtime as the firmware built from rig file `rig` runs it: its constants and its
    /// controller settings.
    pub fn for_rig(kind: ControllerId, rig: &twinrotor_rig::Rig) -> Result<Self, PilError> {
        Self::for_rig_arith(kind, Arithmetic::F32, rig)
    }

    /// [`Self::for_rig`] with the controller in number format `arith` (as the firmware built
    /// with the `fixed` feature runs it).
    pub fn for_rig_arith(
        kind: ControllerId,
        arith: Arithmetic,
        rig: &twinrotor_rig::Rig,
    ) -> Result<Self, PilError> {
        // The rig's f64 period (0.01, not `f64::from(0.01f32)`): the DILQRC design depends
        // on it, and the build script designs at the same.
        let base = build_checksum(kind, arith, rig)?;
        let (controller, table) =
            controllers::build_tunable(kind, arith, rig, rig.control.period_s, base)?;
        Self::with_parts(kind, controller, table, &runtime_rig(rig), base)
    }

    /// The paper rig's controller with other rig constants (to study e.g. the rate filter;
    /// PIL only matches with the firmware's own, [`firmware_rig`]).
    pub fn with_rig(kind: ControllerId, rig: &Rig) -> Result<Self, PilError> {
        let plant = kind.plant();
        let base = checksum_of(kind, Arithmetic::F32, rig, || {
            controllers::dilqr_paper_config(plant.default_dt()).map(|c| c.planes)
        })?;
        let (controller, table) = controllers::build_tunable(
            kind,
            Arithmetic::F32,
            &crate::rig::paper(plant),
            plant.default_dt(),
            base,
        )?;
        Self::with_parts(kind, controller, table, rig, base)
    }

    fn with_parts(
        kind: ControllerId,
        controller: Box<dyn Tunable>,
        table: Option<ParamTable>,
        rig: &Rig,
        checksum: u32,
    ) -> Result<Self, PilError> {
        let sensor = LinkSensor::new(rig)
            .ok_or_else(|| PilError::Config("invalid rate filter constants".into()))?;
        let session = Session::new(
            sensor,
            Boxed(controller),
            NoMotors,
            kind,
            rig,
            checksum,
            ArmingConfig::DEFAULT,
        )
        .with_table(table.map(|table| (table, apply_boxed as Apply<Boxed>)));
        Ok(Self {
            // No timer on the host: the `Hello` cadence is the caller's.
            driver: Driver::lockstep(session, 1),
            out: Vec::with_capacity(MAX_FRAME_LEN),
        })
    }

    /// The runtime as a board in rig mode runs it: a measurement's counts are ignored, the
    /// counts given to [`Self::respond_rig`] (the rig's own encoders) are read instead.
    pub fn set_rig_mode(&mut self) {
        self.driver.set_rig_mode();
    }

    /// The one frame the driver sent since the last call, if any.
    fn sent(&mut self) -> Option<Message> {
        let reply = FrameDecoder::new()
            .push_slice(&self.out)
            .next()
            .and_then(Result::ok);
        self.out.clear();
        reply
    }

    /// `msg` encoded as a board receives it, through the driver.
    fn receive(&mut self, msg: &Message) -> Result<Option<Message>, Exit> {
        let mut buf = [0u8; MAX_FRAME_LEN];
        let frame = encode(msg, &mut buf).map_err(|_| Exit::Protocol)?;
        let out = &mut self.out;
        let result = self
            .driver
            .bytes(frame, &mut |bytes: &[u8]| out.extend_from_slice(bytes));
        let reply = self.sent();
        result.map(|()| reply)
    }

    /// The runtime's answer to one message from the host, as a board would send it (`Ok(None)`:
    /// no answer; `Err`: the run ends).
    pub fn respond(&mut self, msg: &Message) -> Result<Option<Message>, Exit> {
        self.receive(msg)
    }

    /// The answer of a board in rig mode to one frame from the host
    /// (`Ok(None)`: no answer; `Err`: the run ends; the first call switches it to rig mode,
    /// [`Self::set_rig_mode`]): after an accepted measurement, `counts`, the rig's own
    /// encoders, are read and the driver runs one timer period, whose tick answers the
    /// measurement, as the NUCLEO's rig build reads TIM3/TIM4 on its TIM5 period.
    pub fn respond_rig(
        &mut self,
        frame: Result<Message, LinkError>,
        counts: [i32; 2],
    ) -> Result<Option<Message>, Exit> {
        self.driver.set_rig_mode();
        let out = &mut self.out;
        let mut sink = |bytes: &[u8]| out.extend_from_slice(bytes);
        let mut result = self.driver.frame(frame, &mut sink);
        // The simulated rig's clock is the host's measurements: one period per accepted one.
        if result.is_ok() && self.driver.awaits_tick() {
            self.driver.session_mut().sensor_mut().latch(counts);
            result = self.driver.period(&mut sink);
        }
        let reply = self.sent();
        result.map(|()| reply)
    }

    /// The `Hello` this runtime sends.
    pub fn hello(&self) -> Message {
        self.driver.session().hello()
    }
}

impl Target for HostRuntime {
    fn start(&mut self) -> Result<Hello, PilError> {
        match self.hello() {
            Message::Hello {
                protocol_version,
                controller,
                period_us,
            } => Ok(Hello {
                protocol_version,
                controller,
                period_us,
            }),
            other => Err(PilError::Protocol(format!("not a Hello: {other:?}"))),
        }
    }

    fn request(&mut self, request: &Message) -> Result<Status, PilError> {
        match self.receive(request) {
            Ok(Some(Message::Status {
                state,
                reason,
                valid_readings,
            })) => Ok(Status {
                state,
                reason,
                valid_readings,
            }),
            other => Err(PilError::Protocol(format!(
                "the runtime answered {request:?} with {other:?}"
            ))),
        }
    }

    fn exchange(&mut self, measurement: &Message) -> Result<Answer, PilError> {
        match self.receive(measurement) {
            Ok(Some(Message::Command {
                u, faults, angle, ..
            })) => Ok(Answer { u, faults, angle }),
            Ok(other) => Err(PilError::Protocol(format!(
                "the runtime answered {measurement:?} with {other:?}"
            ))),
            Err(exit) => Err(PilError::Protocol(format!(
                "the runtime ended the run ({exit:?}) on {measurement:?}"
            ))),
        }
    }

    fn finish(&mut self) -> Result<(), PilError> {
        Ok(())
    }

    fn param(&mut self, request: &Message) -> Result<Message, PilError> {
        match self.receive(request) {
            Ok(Some(
                answer @ (Message::ParamInfo { .. }
                | Message::ParamAck { .. }
                | Message::ParamRefused { .. }),
            )) => Ok(answer),
            other => Err(PilError::Protocol(format!(
                "the runtime answered {request:?} with {other:?}"
            ))),
        }
    }
}
