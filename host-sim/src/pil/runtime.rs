//! The firmware runtime (`twinrotor-runtime`) on the host: the prediction that a PIL or HIL run
//! must equal bit for bit, and what `run --sensor encoder` runs.
//!
//! It is the boards' own session code: the counts of each measurement go through
//! `LinkSensor` (16-bit wrap, unwrap, scaling, rate filter), `ControlLoop` checks the reading
//! and steps the controller (built as the firmware builds it), and the session derives the
//! fault flags. Only the transport is missing: messages are handed over in memory.

use twinrotor_core::{Command, Controller, Measurement, Reference};
use twinrotor_link::{ControllerId, Message};
use twinrotor_runtime::{
    Arithmetic, ArmingConfig, Exit, Handshake, LatchCounts, LinkSensor, NoMotors, Received, Rig,
    Session,
};

use super::error::PilError;
use super::lockstep::{Answer, Hello, Status, Target};
use crate::controllers::ControllerPlant as _;
use crate::controllers::{self, ControllerError};
use crate::scenario::PlantDefaults as _;
use crate::scenario::PlantKind;

/// The firmware's constants of a plant's paper rig (what the firmware compiles when no
/// `TWINROTOR_RIG` is given).
pub fn firmware_rig(plant: PlantKind) -> Rig {
    runtime_rig(&crate::rig::paper(plant))
}

/// The firmware's constants of `rig`, as its build script generates them.
pub fn runtime_rig(rig: &twinrotor_rig::Rig) -> Rig {
    rig.firmware_constants()
}

/// The arming checksum of the firmware built for `kind` in `arith` from rig file `rig`: its
/// constants, its number format, and for the DILQRC the gains its build script designs at the
/// rig's period (the host designs the same, bit for bit).
pub fn config_checksum(
    kind: ControllerId,
    arith: Arithmetic,
    rig: &twinrotor_rig::Rig,
) -> Result<u32, PilError> {
    checksum_of(kind, arith, &runtime_rig(rig), || {
        controllers::dilqr_config(rig, rig.control.period_s).map(|c| c.planes)
    })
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
struct Boxed(Box<dyn Controller>);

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

/// The firmware runtime on the host, as a lockstep [`Target`].
pub struct HostRuntime {
    session: Session<LinkSensor, Boxed, NoMotors>,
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
        let controller = controllers::build_arith(kind, arith, rig, rig.control.period_s)?;
        let checksum = config_checksum(kind, arith, rig)?;
        Self::with_parts(kind, controller, &runtime_rig(rig), checksum)
    }

    /// The paper rig's controller with other rig constants (to study e.g. the rate filter;
    /// PIL only matches with the firmware's own, [`firmware_rig`]).
    pub fn with_rig(kind: ControllerId, rig: &Rig) -> Result<Self, PilError> {
        let plant = kind.plant();
        let controller = controllers::build(kind, plant, plant.default_dt())?;
        let checksum = checksum_of(kind, Arithmetic::F32, rig, || {
            controllers::dilqr_paper_config(plant.default_dt()).map(|c| c.planes)
        })?;
        Self::with_parts(kind, controller, rig, checksum)
    }

    fn with_parts(
        kind: ControllerId,
        controller: Box<dyn Controller>,
        rig: &Rig,
        checksum: u32,
    ) -> Result<Self, PilError> {
        let sensor = LinkSensor::new(rig)
            .ok_or_else(|| PilError::Config("invalid rate filter constants".into()))?;
        Ok(Self {
            session: Session::new(
                sensor,
                Boxed(controller),
                NoMotors,
                kind,
                rig,
                checksum,
                ArmingConfig::DEFAULT,
            ),
        })
    }

    /// The runtime's answer to one message from the host, as a board would send it (`Ok(None)`:
    /// no answer; `Err`: the run ends).
    pub fn respond(&mut self, msg: &Message) -> Result<Option<Message>, Exit> {
        self.session.on_frame(Ok(*msg))
    }

    /// The answer of a board in rig mode to one frame from the host (`Ok(None)`: no answer;
    /// `Err`: the run ends): a measurement's counts are ignored and `counts`, the rig's own
    /// encoders, are read instead, as the NUCLEO's rig build reads TIM3/TIM4.
    pub fn respond_rig(
        &mut self,
        frame: Result<Message, twinrotor_link::LinkError>,
        counts: [i32; 2],
    ) -> Result<Option<Message>, Exit> {
        match self.session.receive(frame) {
            Received::Measurement { seq, reference, .. } => {
                self.session.sensor_mut().latch(counts);
                Ok(Some(self.session.tick(seq, &reference)))
            }
            Received::Reply(reply) => Ok(Some(reply)),
            Received::Exit(exit) => Err(exit),
            Received::Nothing => Ok(None),
        }
    }

    /// The `Hello` this runtime sends.
    pub fn hello(&self) -> Message {
        self.session.hello()
    }
}

impl Target for HostRuntime {
    fn start(&mut self) -> Result<Hello, PilError> {
        match self.session.hello() {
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
        match self.session.on_frame(Ok(*request)) {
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
        match self.session.on_frame(Ok(*measurement)) {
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
}
