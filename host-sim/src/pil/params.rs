//! The host's side of the parameter protocol (link version 5, `twinrotor_runtime::params` on
//! the board): read the board's table, set one entry, and the table as the host keeps it.

/// One entry of a board's parameter table, as its `ParamInfo` described it.
#[derive(Clone, Debug, PartialEq)]
pub struct BoardParam {
    /// Index in the table.
    pub index: u8,
    /// Name (`"k0.th"`, `"own0.kp"`, …).
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Smallest value a set may give it.
    pub min: f32,
    /// Largest value a set may give it.
    pub max: f32,
    /// The value the board runs.
    pub value: f32,
    /// May change while armed.
    pub live: bool,
}
