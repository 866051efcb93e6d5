//! The firmware runtime (`twinrotor-runtime`) on the host: the prediction that a PIL or HIL run
//! must equal bit for bit, and what `run --sensor encoder` runs.
//!
//! It is the boards' own session code: the counts of each measurement go through
//! `LinkSensor` (16-bit wrap, unwrap, scaling, rate filter), `ControlLoop` checks the reading
//! and steps the controller (built as the firmware builds it), and the session derives the
//! fault flags. Only the transport is missing: messages are handed over in memory.

use std::num::NonZeroU32;

use twinrotor_core::{Command, Controller, Measurement, Reference};
use twinrotor_link::{ControllerId, Message};
use twinrotor_runtime::{LinkSensor, NoMotors, Rig, Session};

use super::error::PilError;
use super::lockstep::{Answer, Hello, Target};
use crate::controllers::{self, ControllerKind};
use crate::scenario::PlantKind;

/// The firmware's constants of a plant's paper rig (what the firmware compiles when no
/// `TWINROTOR_RIG` is given).
pub fn firmware_rig(plant: PlantKind) -> Rig {
    runtime_rig(&crate::rig::paper(plant))
}

/// The firmware's constants of `rig`, as its build script generates them.
pub fn runtime_rig(rig: &twinrotor_rig::Rig) -> Rig {
    let c = rig.firmware_constants();
    // A valid rig file has no zero counts; `MIN` only keeps the type honest.
    let counts = c
        .counts_per_rev
        .map(|n| NonZeroU32::new(n).unwrap_or(NonZeroU32::MIN));
    Rig {
        period_s: c.period_s,
        period_us: c.period_us,
        counts_per_rev: counts,
        rate_time_constant_s: c.rate_time_constant_s,
        plausibility: c.plausibility,
        max_angle_step: c.max_angle_step,
        limits: c.limits,
    }
}

/// The link's name of a controller.
pub fn controller_id(kind: ControllerKind) -> ControllerId {
    match kind {
        ControllerKind::Fuzzy => ControllerId::Fuzzy,
        ControllerKind::Lqr => ControllerId::Lqr,
        ControllerKind::Dilqr => ControllerId::Dilqr,
        ControllerKind::Ccpid => ControllerId::Ccpid,
    }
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
}

/// The firmware runtime on the host, as a lockstep [`Target`].
pub struct HostRuntime {
    session: Session<LinkSensor, Boxed, NoMotors>,
}

impl HostRuntime {
    /// The runtime as the firmware built for `kind` (on the paper's rig) runs it.
    pub fn new(kind: ControllerKind) -> Result<Self, PilError> {
        Self::for_rig(kind, &crate::rig::paper(kind.plant()))
    }

    /// The runtime as the firmware built from rig file `rig` runs it: its constants and its
    /// controller settings.
    pub fn for_rig(kind: ControllerKind, rig: &twinrotor_rig::Rig) -> Result<Self, PilError> {
        // The rig's f64 period (0.01, not `f64::from(0.01f32)`): the DILQRC design depends
        // on it, and the build script designs at the same.
        let controller =
            controllers::build_on(kind, rig, rig.control.period_s).map_err(PilError::Config)?;
        Self::with_parts(kind, controller, &runtime_rig(rig))
    }

    /// The paper rig's controller with other rig constants (to study e.g. the rate filter;
    /// PIL only matches with the firmware's own, [`firmware_rig`]).
    pub fn with_rig(kind: ControllerKind, rig: &Rig) -> Result<Self, PilError> {
        let plant = kind.plant();
        let controller =
            controllers::build(kind, plant, plant.default_dt()).map_err(PilError::Config)?;
        Self::with_parts(kind, controller, rig)
    }

    fn with_parts(
        kind: ControllerKind,
        controller: Box<dyn Controller>,
        rig: &Rig,
    ) -> Result<Self, PilError> {
        let sensor = LinkSensor::new(rig)
            .ok_or_else(|| PilError::Config("invalid rate filter constants".into()))?;
        Ok(Self {
            session: Session::new(
                sensor,
                Boxed(controller),
                NoMotors,
                controller_id(kind),
                rig,
            ),
        })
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

    fn exchange(&mut self, measurement: &Message) -> Result<Answer, PilError> {
        match self.session.on_frame(Ok(*measurement)) {
            Ok(Some(Message::Command { u, faults, .. })) => Ok(Answer { u, faults }),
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
