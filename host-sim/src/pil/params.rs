//! The host's side of the parameter protocol (link version 5, `twinrotor_runtime::params` on
//! the board): read the board's table, set one entry, and the table as the host keeps it.

use twinrotor_link::Message;
use twinrotor_runtime::params::Param;

use super::console::{Change, Notice};
use super::error::PilError;
use super::exchange::Target;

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

impl BoardParam {
    /// The entry a `ParamInfo` describes (`None` for another message).
    pub fn from_info(info: &Message) -> Option<Self> {
        match *info {
            Message::ParamInfo {
                index,
                name,
                unit,
                min,
                max,
                value,
                live,
            } => {
                // The runtime's entry reads its zero-padded name and unit.
                let entry = Param {
                    name,
                    unit,
                    min,
                    max,
                    value,
                    live,
                };
                Some(Self {
                    index,
                    name: entry.name().to_string(),
                    unit: entry.unit().to_string(),
                    min,
                    max,
                    value,
                    live,
                })
            }
            _ => None,
        }
    }
}

/// The entries of a table the host built (the one a firmware built from the same rig starts
/// with), as the board would describe them.
pub fn from_table(table: &twinrotor_runtime::params::ParamTable) -> Vec<BoardParam> {
    (0u8..)
        .zip(table.entries())
        .filter_map(|(index, p)| BoardParam::from_info(&p.info(index)))
        .collect()
}

/// The board's whole table: `ParamList{0}`, `{1}`, … until the board refuses an index (its
/// table's end; a build without a table refuses index 0).
pub fn read_table(target: &mut dyn Target) -> Result<Vec<BoardParam>, PilError> {
    let mut table = Vec::new();
    for index in 0..=u8::MAX {
        match target.param(&Message::ParamList { index })? {
            Message::ParamRefused { .. } => break,
            info => match BoardParam::from_info(&info) {
                Some(param) if param.index == index => table.push(param),
                _ => {
                    return Err(PilError::Protocol(format!(
                        "the board answered ParamList{{{index}}} with {info:?}"
                    )));
                }
            },
        }
    }
    Ok(table)
}

/// The entry of `table` named `name`; an error naming the table's names if none is.
pub fn find<'t>(table: &'t [BoardParam], name: &str) -> Result<&'t BoardParam, PilError> {
    table.iter().find(|p| p.name == name).ok_or_else(|| {
        let names: Vec<&str> = table.iter().map(|p| p.name.as_str()).collect();
        PilError::Config(if names.is_empty() {
            format!("no parameter '{name}': this board's controller has no parameter table")
        } else {
            format!(
                "no parameter '{name}' on this board (it has {})",
                names.join(", ")
            )
        })
    })
}

/// The board's answer to a set, as a notice.
pub fn notice(answer: &Message) -> Option<Notice> {
    match *answer {
        Message::ParamAck {
            index,
            value,
            checksum,
        } => Some(Notice::Accepted {
            index,
            value,
            checksum,
        }),
        Message::ParamRefused { index, reason } => Some(Notice::Refused { index, reason }),
        _ => None,
    }
}

/// Set entry `index` to `value`: the board's answer as a notice.
pub fn set(target: &mut dyn Target, index: u8, value: f32) -> Result<Notice, PilError> {
    let answer = target.param(&Message::ParamSet { index, value })?;
    notice(&answer).ok_or_else(|| {
        PilError::Protocol(format!(
            "the board answered ParamSet{{{index}}} with {answer:?}"
        ))
    })
}

/// A scheduled change `PERIOD:NAME=VALUE` (`--set`), its name resolved later against the
/// board's table.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedChange {
    /// Period index from the start of the scenario.
    pub period: usize,
    /// Parameter name.
    pub name: String,
    /// New value.
    pub value: f32,
}

impl std::str::FromStr for NamedChange {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("expected PERIOD:NAME=VALUE (e.g. 2000:k0.th=30), got '{s}'");
        let (period, rest) = s.split_once(':').ok_or_else(bad)?;
        let (name, value) = rest.split_once('=').ok_or_else(bad)?;
        let period = period.trim().parse().map_err(|_| bad())?;
        let value: f32 = value.trim().parse().map_err(|_| bad())?;
        if !value.is_finite() || name.trim().is_empty() {
            return Err(bad());
        }
        Ok(Self {
            period,
            name: name.trim().to_string(),
            value,
        })
    }
}

/// `changes` with their names resolved against the board's `table`.
pub fn resolve(table: &[BoardParam], changes: &[NamedChange]) -> Result<Vec<Change>, PilError> {
    changes
        .iter()
        .map(|c| {
            Ok(Change {
                period: c.period,
                index: find(table, &c.name)?.index,
                value: c.value,
            })
        })
        .collect()
}
