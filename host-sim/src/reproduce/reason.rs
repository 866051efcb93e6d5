//! The catalogue of reasons a cell may differ from the paper by more than 5 %, and a reason
//! evaluated for its cell: plain data, which the paper's tables ([`super::paper`]) record and
//! [`super::reasons`] evaluates.

/// What kind of explanation a reason is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ReasonKind {
    /// The paper prints too few digits (of the value itself or of a gain it simulated with).
    PrintedPrecision,
    /// Ours is not the paper's controller (its design is unpublished).
    NotThePapersController,
    /// The paper's design used data it does not print (weights).
    UnprintedDesign,
    /// The paper's model differs from ours where it does not print enough to tell.
    UnprintedModel,
    /// A run setting the paper does not print (run length, how a disturbance is injected).
    UnprintedSetting,
    /// Follows from another cell's difference, named in the text.
    FollowsFromAnotherCell,
    /// Not reproduced; the cause is not isolated.
    NotReproduced,
}

impl ReasonKind {
    /// All kinds, in report order.
    pub const ALL: [Self; 7] = [
        Self::PrintedPrecision,
        Self::NotThePapersController,
        Self::UnprintedDesign,
        Self::UnprintedModel,
        Self::UnprintedSetting,
        Self::FollowsFromAnotherCell,
        Self::NotReproduced,
    ];

    /// Machine-readable name (JSON).
    pub fn id(self) -> &'static str {
        match self {
            Self::PrintedPrecision => "printed_precision",
            Self::NotThePapersController => "not_the_papers_controller",
            Self::UnprintedDesign => "unprinted_design",
            Self::UnprintedModel => "unprinted_model",
            Self::UnprintedSetting => "unprinted_setting",
            Self::FollowsFromAnotherCell => "follows_from_another_cell",
            Self::NotReproduced => "not_reproduced",
        }
    }

    /// What a reader sees.
    pub fn label(self) -> &'static str {
        match self {
            Self::PrintedPrecision => "printed precision",
            Self::NotThePapersController => "not the paper's controller",
            Self::UnprintedDesign => "design data the paper does not print",
            Self::UnprintedModel => "model detail the paper does not print",
            Self::UnprintedSetting => "run setting the paper does not print",
            Self::FollowsFromAnotherCell => "follows from another cell",
            Self::NotReproduced => "not reproduced, cause not isolated",
        }
    }
}

/// Why a cell differs from the paper by more than 5 %.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Reason {
    /// Our value rounds to the printed one: the paper prints too few digits for 5 %.
    Rounding,
    /// TRAS CCPIDC: the paper's is INTECO's (unpublished), ours is the project's own.
    NotThePapersCcpidc,
    /// Taskin FF+LQR+PID steady-state error: the paper simulated the unrounded (a.13) gain.
    UnroundedGain,
    /// Taskin case 3 yaw FF+LQR+PID steady-state error: a tiny residue of the slowest mode.
    SlowModeResidue,
    /// Taskin case 3 yaw fuzzy MSE: our yaw lags the paper's by a few hundredths of a second.
    FuzzyYawLag,
    /// TRAS DILQRC horizontal step: as slow as its linear design (Table 2's Q reading).
    SlowHorizontalDesign,
    /// TRAS DILQRC vertical rise: our plant is faster than the design model.
    FastVerticalPlant,
    /// TRAS DILQRC vertical overshoot and settling: the paper's 10 % overshoot is not reproduced.
    NoVerticalOvershoot,
    /// TRAS Table 4 horizontal IAE: follows from the slower horizontal step.
    SlowerHorizontalIae,
    /// TRAS Table 4 vertical IAE: follows from the paper's overshooting vertical step.
    OvershootingVerticalIae,
    /// TRAS Table 6 IAE: the disturbance adds what it adds in the paper; the rest is Table 4's.
    DisturbanceShareIae,
    /// TRAS IAC: mostly the steady input that holds the plant, set by the unprinted coupling /
    /// gravity.
    HoldInput,
    /// TRAS Table 6 vertical IAC: less hold input, partly offset by the swings after 25 s.
    HoldInputDisturbed,
    /// TRAS TV on the step and square waves: almost all right after the reference jumps.
    JumpTv,
    /// TRAS Table 6 TV: the output disturbance drives our DILQRC between its limits.
    DisturbanceTv,
    /// TRAS Table 5: the paper gives no run length and no single length fits.
    SquareLength,
}

impl Reason {
    /// Its kind.
    pub fn kind(self) -> ReasonKind {
        match self {
            Self::Rounding | Self::UnroundedGain => ReasonKind::PrintedPrecision,
            Self::NotThePapersCcpidc => ReasonKind::NotThePapersController,
            Self::SlowHorizontalDesign => ReasonKind::UnprintedDesign,
            Self::SlowModeResidue
            | Self::FuzzyYawLag
            | Self::FastVerticalPlant
            | Self::HoldInput
            | Self::HoldInputDisturbed => ReasonKind::UnprintedModel,
            Self::SquareLength | Self::DisturbanceTv => ReasonKind::UnprintedSetting,
            Self::SlowerHorizontalIae
            | Self::OvershootingVerticalIae
            | Self::DisturbanceShareIae => ReasonKind::FollowsFromAnotherCell,
            Self::NoVerticalOvershoot | Self::JumpTv => ReasonKind::NotReproduced,
        }
    }
}

/// A number the reproduction computed and a reason quotes.
#[derive(Clone, Debug, PartialEq)]
pub struct Quoted {
    /// Unique name, e.g. `taskin/unrounded_sse/case1/pitch`.
    pub key: String,
    /// The value (rendered into the text with the precision shown there).
    pub value: f64,
}

/// A reason, evaluated for its cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation {
    /// The reason.
    pub reason: Reason,
    /// The text, rendered from the reproduction's values.
    pub text: String,
    /// The computed figures the text quotes (values read from the tables are not listed: the
    /// tables' own tests pin them).
    pub quoted: Vec<Quoted>,
    /// Whether the reason's claim holds on this reproduction.
    pub holds: bool,
    /// The claim that was checked, in words (for a failing test's message).
    pub claim: String,
}
