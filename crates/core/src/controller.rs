//! The one controller interface shared by firmware, simulator and link.

use crate::plausibility::{AngleSlew, Inputs, Plausibility, PlausibleBits, Rejection};
use crate::signals::{Command, Measurement, Reference};

/// What every controller of this crate wraps its step in: the input check of its
/// [`Plausibility`] with the jump check ([`AngleSlew`]), the last rejection (for
/// [`Controller::rejection`]), the command a step on a rejected measurement returns, and the
/// reference a step on a rejected reference runs on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct InputGuard {
    slew: AngleSlew,
    /// The plausibility the guard was built with, for the fast path's integer comparisons
    /// (every controller checks against the plausibility of its own, fixed, configuration).
    bits: PlausibleBits,
    rejection: Option<Rejection>,
    /// The command of the last accepted step (`zero` before the first).
    last: Command,
    /// The controller's zero command: 0 saturated into its output limits per axis.
    zero: Command,
    /// Rejected measurements in a row over which `last` is held ([`Plausibility::hold_periods`]).
    hold_periods: u32,
    /// The rejection that expired the hold: the command is `zero` until a reset.
    latched: Option<Rejection>,
    /// The last plausible value of each checked reference value (NaN before the first).
    reference: Reference,
    /// The reference of the current step with its rejected values replaced.
    held: Reference,
}

/// A step the guard lets through: the periods since the previously accepted step (see
/// [`AngleSlew::admit`]) and the reference to run it on (the given one, or the guard's held
/// one that replaces it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Admitted<'a> {
    pub(crate) periods: u32,
    pub(crate) reference: &'a Reference,
}

/// No reference value seen yet.
const NO_REFERENCE: Reference = Reference {
    angle: [f32::NAN; 2],
    rate: [f32::NAN; 2],
};

impl InputGuard {
    /// A guard at control period `dt` (s), with the rate bounds of `plausibility` and `zero`
    /// as the controller's zero command (0 within its limits).
    pub(crate) const fn new(plausibility: &Plausibility, dt: f32, zero: Command) -> Self {
        Self {
            slew: AngleSlew::new(plausibility.rate, dt),
            bits: PlausibleBits::new(plausibility),
            rejection: None,
            last: zero,
            zero,
            hold_periods: plausibility.hold_periods(dt),
            latched: None,
            reference: NO_REFERENCE,
            held: NO_REFERENCE,
        }
    }

    /// Check the `inputs` the controller uses (a constant at each call site, so the checks of
    /// unused inputs fold away). The step goes on (`Ok`) when the measurement is accepted, and
    /// ends with [`accept`](Self::accept); it runs on the returned reference: the given one, or,
    /// when one of its checked values is rejected, that value replaced by its last plausible
    /// one (the rejection is still recorded for [`rejection`](Self::rejection): a corrupt
    /// set-point does not make the plant unobservable, so the loop stays closed on the last
    /// good one). `Err(command)`: the measurement is rejected (or the reference is, before any
    /// of its values was plausible); `command` is what the step returns: the last accepted
    /// command, or zero once the hold has expired (latched until [`reset`](Self::reset)).
    #[inline(always)]
    pub(crate) fn admit<'a>(
        &'a mut self,
        plausibility: &Plausibility,
        inputs: Inputs,
        reference: &'a Reference,
        measurement: &Measurement,
    ) -> Result<Admitted<'a>, Command> {
        // Every step on good inputs: all of them checked at once.
        let plausible = self.bits.all_plausible(reference, measurement, inputs);
        if self.slew.admit_fast(inputs, measurement, plausible) {
            self.rejection = None;
            self.remember(inputs, reference);
            return Ok(Admitted {
                periods: 1,
                reference,
            });
        }
        self.admit_detailed(plausibility, inputs, reference, measurement)
    }

    /// Keep the checked values of a plausible `reference`.
    #[inline(always)]
    fn remember(&mut self, inputs: Inputs, reference: &Reference) {
        if inputs.reference_angle {
            self.reference.angle = reference.angle;
        }
        if inputs.reference_rate {
            self.reference.rate = reference.rate;
        }
    }

    /// [`admit`](Self::admit) after its fast path failed: the measurement first, then the
    /// reference.
    #[cold]
    #[inline(never)]
    fn admit_detailed<'a>(
        &'a mut self,
        plausibility: &Plausibility,
        inputs: Inputs,
        reference: &'a Reference,
        measurement: &Measurement,
    ) -> Result<Admitted<'a>, Command> {
        if self.latched.is_some() {
            return Err(self.zero);
        }
        let measured = Inputs {
            reference_angle: false,
            reference_rate: false,
            ..inputs
        };
        let referenced = Inputs {
            angle: false,
            rate: false,
            ..inputs
        };
        match self
            .slew
            .admit(plausibility, measured, reference, measurement)
        {
            Ok(periods) => {
                if plausibility.all_plausible(reference, measurement, referenced) {
                    self.rejection = None;
                    self.remember(inputs, reference);
                    Ok(Admitted { periods, reference })
                } else {
                    self.hold_reference(plausibility, referenced, reference, periods)
                }
            }
            Err(rejection) => {
                self.rejection = Some(rejection);
                // The slew check counts the rejected steps in a row, this one included.
                if self.slew.rejected_in_a_row() > self.hold_periods {
                    self.latched = Some(rejection);
                    Err(self.zero)
                } else {
                    Err(self.last)
                }
            }
        }
    }

    /// [`admit`](Self::admit) for an accepted measurement and a reference with an implausible
    /// value among `referenced`: that value replaced by its last plausible one.
    fn hold_reference(
        &mut self,
        plausibility: &Plausibility,
        referenced: Inputs,
        reference: &Reference,
        periods: u32,
    ) -> Result<Admitted<'_>, Command> {
        let mut held = *reference;
        let checked = [
            (
                referenced.reference_angle,
                &mut held.angle,
                &mut self.reference.angle,
                plausibility.reference_angle,
            ),
            (
                referenced.reference_rate,
                &mut held.rate,
                &mut self.reference.rate,
                plausibility.reference_rate.map(|max| [-max, max]),
            ),
        ];
        for (_, values, last, ranges) in checked.into_iter().filter(|(checked, ..)| *checked) {
            for ((value, last), [lo, hi]) in values.iter_mut().zip(last.iter_mut()).zip(ranges) {
                // `false` for NaN, and for any value under a NaN bound.
                if value.is_finite() && lo <= *value && *value <= hi {
                    *last = *value;
                } else {
                    *value = *last;
                }
            }
        }
        // Finite here means plausible (the last plausible values, or NaN before any).
        self.rejection = plausibility
            .check_inputs(reference, &Measurement::default(), referenced)
            .err();
        let known =
            |checked: bool, values: [f32; 2]| !checked || values.iter().all(|v| !v.is_nan());
        let known = known(referenced.reference_angle, held.angle)
            && known(referenced.reference_rate, held.rate);
        if known {
            self.held = held;
            Ok(Admitted {
                periods,
                reference: &self.held,
            })
        } else {
            Err(self.last)
        }
    }

    /// Remember the command of an accepted step and return it.
    #[inline]
    pub(crate) fn accept(&mut self, command: Command) -> Command {
        self.last = command;
        command
    }

    /// What the last [`admit`](Self::admit) rejected, if anything.
    pub(crate) fn rejection(&self) -> Option<Rejection> {
        self.rejection
    }

    /// The rejection that expired the hold, while latched.
    pub(crate) fn latched(&self) -> Option<Rejection> {
        self.latched
    }

    /// Back to the just-constructed state.
    pub(crate) fn reset(&mut self) {
        self.slew.reset();
        self.rejection = None;
        self.latched = None;
        self.last = self.zero;
        self.reference = NO_REFERENCE;
        self.held = NO_REFERENCE;
    }
}

/// A fixed-step, two-input two-output controller.
///
/// Implementations are constructed with their control period and must make `step()`
/// allocation-free, panic-free and of constant cost.
///
/// ```
/// use twinrotor_core::fuzzy::{FuzzyController, Taskin};
/// use twinrotor_core::{Controller, Measurement, Reference, lqr::LqrPid, pid::CrossCoupledPid};
/// use twinrotor_rig::papers;
///
/// // Every controller holds its last command over a rejected measurement, and says why.
/// fn holds_over_a_nan(c: &mut impl Controller) -> bool {
///     let r = Reference { angle: [0.1, 0.0], rate: [0.0; 2] };
///     let good = c.step(&r, &Measurement::default());
///     let bad = c.step(&r, &Measurement { angle: [f32::NAN, 0.0], rate: [0.0; 2] });
///     bad == good && c.rejection().is_some()
/// }
/// let (trms, tras) = (papers::taskin().control.period_s as f32, papers::inteco().control.period_s as f32);
/// assert!(holds_over_a_nan(&mut LqrPid::new(trms, papers::taskin_lqr())?));
/// assert!(holds_over_a_nan(&mut FuzzyController::new(trms, Taskin, papers::taskin_fuzzy())));
/// assert!(holds_over_a_nan(&mut CrossCoupledPid::new(tras, papers::inteco_ccpid())?));
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
pub trait Controller {
    /// One control tick: compute the (saturated) motor command from the reference and the
    /// measurement taken at this tick, and advance the internal state by one period.
    fn step(&mut self, reference: &Reference, measurement: &Measurement) -> Command;

    /// Return the internal state (integrators, observers, filters) to its initial value.
    fn reset(&mut self);

    /// The control period this controller was built for, in seconds.
    fn period(&self) -> f32;

    /// What the last [`step`](Self::step) rejected, if anything (`None` after a step on
    /// accepted inputs, after [`reset`](Self::reset), and before the first step).
    ///
    /// Every controller of this crate checks the inputs it uses against the
    /// [`Plausibility`] of its configuration before they reach its state, the measurement
    /// first.
    ///
    /// - **A rejected measurement** (angle or rate; also a measured angle that jumped, see
    ///   [`AngleSlew`]): the state is left exactly as it was and the step
    ///   returns the last command it computed from accepted inputs (zero before the first one;
    ///   "zero" is [`Command::ZERO`] saturated into the output limits, should they exclude 0):
    ///   one bad sample is a glitch to ride over, not a reason to drop the rig, and the held
    ///   command is the best estimate of the right one. The hold lasts at most
    ///   [`Plausibility::hold_s`] (the whole periods in it): the next rejected measurement
    ///   expires it, and from then on the command is zero and the fault is latched
    ///   ([`latched`](Self::latched)) until [`reset`](Self::reset), whatever the inputs: a
    ///   sensor that stays bad is a dead sensor, a held command that outlasts the plant's
    ///   time constants drives it anywhere, and without power both rigs come to rest.
    /// - **A rejected reference with an accepted measurement** (a reference angle or rate that
    ///   is not plausible): the step runs as usual, with each rejected reference value replaced
    ///   by the last plausible value of that input. A corrupt set-point does not make the plant
    ///   unobservable, so the loop stays closed on the last good one, for as long as it lasts
    ///   (no hold limit); before any value of that input was plausible the step is rejected like
    ///   a measurement. The rejection is reported all the same.
    ///
    /// A reference that is plausible but wrong (a burst of 0 rad set-points) cannot be told
    /// from a real move and is followed. [`ControlLoop`](crate::hw::ControlLoop) applies the
    /// same check, latches a fault on the first bad tick (reference included) and stops the
    /// motors.
    fn rejection(&self) -> Option<Rejection> {
        None
    }

    /// The rejected measurement that expired the hold (see [`rejection`](Self::rejection)), while
    /// the controller is latched: every step then returns zero (within the output limits) and
    /// leaves the state alone until [`reset`](Self::reset). `None` while not latched.
    fn latched(&self) -> Option<Rejection> {
        None
    }
}
