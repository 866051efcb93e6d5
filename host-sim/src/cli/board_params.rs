//! `twinrotor-sim board params list|get|set|save`: the board's parameter table
//! (`twinrotor_runtime::params`, link protocol 5), and writing it back into the rig file it
//! was built from, so that the rig file stays the one source of the gains.
//!
//! A board's table lives for one session, from its `Hello` to the host's `Stop` (the NUCLEO
//! resets at `Stop`, `sim-board` and QEMU end): each command here is one session, and so is a
//! `board` run (whose `--set`, live changes and `--save-params` act within it).

use std::path::{Path, PathBuf};
use std::time::Duration;

use twinrotor_rig::Rig;
use twinrotor_runtime::Arithmetic;
use twinrotor_runtime::params::{self, Param, ParamTable};

use super::board_link::{CtrlC, connect};
use crate::cli::CliError;
use crate::controllers::{self, ControllerId, ControllerPlant as _};
use crate::pil::Target;
use crate::pil::console::Notice;
use crate::pil::params::{BoardParam, find, read_table, set};

/// Arguments of `board params`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// What to do with the table.
    #[command(subcommand)]
    pub action: Action,
    /// The board's serial port (`--port`, `--baud`, `--hello-timeout-ms`).
    #[command(flatten)]
    pub serial: super::shared::SerialArgs,
    /// Bound on each answer, ms.
    #[arg(long, default_value_t = 500)]
    pub timeout_ms: u64,
}

/// The `board params` actions.
#[derive(clap::Subcommand, Debug)]
pub enum Action {
    /// Print the table: index, name, unit, range, value, live-tunable.
    List,
    /// Print the values of the named parameters, one per line.
    Get {
        /// Parameter names (`board params list`).
        #[arg(required = true)]
        names: Vec<String>,
    },
    /// Set parameters (NAME=VALUE, in order) by the board's rules (range, stability; the
    /// board is disarmed here, so every parameter may change) and print its new checksum;
    /// with `--out`, save the resulting table as `save` does.
    Set {
        /// NAME=VALUE pairs.
        #[arg(required = true, value_name = "NAME=VALUE")]
        changes: Vec<String>,
        /// Write the rig file with the resulting table.
        #[arg(long, value_name = "RIG.toml")]
        out: Option<PathBuf>,
        /// The rig file the board was built from (`--rig`).
        #[command(flatten)]
        rig: crate::rig::RigArg,
    },
    /// Write the rig file (`--rig`, comments kept) with the board's table in place of its
    /// gains: a build from it flies what the board flies (the same table and checksum).
    Save {
        /// The rig file to write.
        #[arg(long, value_name = "RIG.toml")]
        out: PathBuf,
        /// The rig file the board was built from (`--rig`).
        #[command(flatten)]
        rig: crate::rig::RigArg,
        /// The board's number format (`--arith`).
        #[command(flatten)]
        format: super::shared::ArithArgs,
    },
}

/// Run the subcommand: one session with the board, ended with `Stop`.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let mut signals = CtrlC::block()?;
    let frame = Duration::from_millis(args.timeout_ms.max(1));
    let (mut target, hello) = connect(&args.serial, frame, true, "board params", &mut signals)?;
    let result = act(&args.action, &mut target, hello.controller);
    // The session ends (the board's table returns to its build's at its next session).
    let _ = target.finish();
    result
}

fn act(action: &Action, target: &mut dyn Target, kind: ControllerId) -> Result<(), CliError> {
    let table = read_table(target)?;
    match action {
        Action::List => {
            crate::out!("{}", list(&table, kind));
            Ok(())
        }
        Action::Get { names } => {
            for name in names {
                crate::outln!("{} = {}", name, find(&table, name)?.value);
            }
            Ok(())
        }
        Action::Set { changes, out, rig } => {
            let saved = out
                .as_ref()
                .map(|o| rig_file(rig).map(|r| (o, r)))
                .transpose()?;
            let mut checksum = None;
            for change in changes {
                let (name, value) = parse_assignment(change)?;
                let index = find(&table, name)?.index;
                match set(target, index, value)? {
                    Notice::Accepted { checksum: c, .. } => checksum = Some(c),
                    Notice::Refused { reason, .. } => {
                        return Err(CliError::from(format!(
                            "the board refused {name} = {value}: {}",
                            reason.as_str()
                        )));
                    }
                    Notice::Status(_) => {}
                }
            }
            if let Some(c) = checksum {
                crate::outln!("the board's configuration checksum is now 0x{c:08x}");
            }
            if let Some((out, (path, original, rig))) = saved {
                let table = read_table(target)?;
                save(out, path, &original, &rig, kind, Arithmetic::F32, &table)?;
            }
            Ok(())
        }
        Action::Save { out, rig, format } => {
            let (path, original, rig) = rig_file(rig)?;
            save(out, path, &original, &rig, kind, format.arith, &table)
        }
    }
}

/// `NAME=VALUE` with a finite value.
fn parse_assignment(text: &str) -> Result<(&str, f32), CliError> {
    let bad = || CliError::from(format!("expected NAME=VALUE, got '{text}'"));
    let (name, value) = text.split_once('=').ok_or_else(bad)?;
    let value: f32 = value.trim().parse().map_err(|_| bad())?;
    if !value.is_finite() {
        return Err(bad());
    }
    Ok((name.trim(), value))
}

/// The table as text: one line per parameter.
pub fn list(table: &[BoardParam], kind: ControllerId) -> String {
    if table.is_empty() {
        return format!(
            "the {} board has no parameter table (docs/arming.md §Parameters)\n",
            kind.name()
        );
    }
    let mut s = format!(
        "{:>5}  {:<16} {:<8} {:>14} {:>14} {:>14}  live\n",
        "index", "name", "unit", "min", "max", "value"
    );
    for p in table {
        s += &format!(
            "{:>5}  {:<16} {:<8} {:>14} {:>14} {:>14}  {}\n",
            p.index,
            p.name,
            p.unit,
            p.min,
            p.max,
            p.value,
            if p.live { "yes" } else { "no" }
        );
    }
    s
}

/// The name of entry `index` of `table` (its index if unknown).
pub fn name_of(table: &[BoardParam], index: u8) -> String {
    table
        .iter()
        .find(|p| p.index == index)
        .map_or_else(|| format!("parameter {index}"), |p| p.name.clone())
}

/// The rig file a save starts from: its path (for messages), its text and the rig.
pub fn rig_file(rig: &crate::rig::RigArg) -> Result<(PathBuf, String, Rig), CliError> {
    let Some(path) = rig.rig.as_deref() else {
        return Err(CliError::from(
            "saving the board's parameters needs --rig, the rig file the board was built from",
        ));
    };
    let rig = crate::rig::read(path)?;
    let original = crate::rig::original_text(rig.kind(), Some(path))?;
    Ok((path.to_path_buf(), original, rig))
}

/// Write `rig` (read from `path`, text `original`) with the board's `table` in place of its
/// gains to `out`; refused unless a build from the written file starts with exactly the
/// board's table (every value bit for bit).
pub fn save(
    out: &Path,
    path: PathBuf,
    original: &str,
    rig: &Rig,
    kind: ControllerId,
    arith: Arithmetic,
    table: &[BoardParam],
) -> Result<(), CliError> {
    let saved = with_table(rig, kind, table)?;
    let (_, built) = controllers::build_tunable(kind, arith, &saved, saved.control.period_s, 0)?;
    let built = built.map(|t| t.entries().to_vec()).unwrap_or_default();
    let same = built.len() == table.len()
        && built
            .iter()
            .zip(table)
            .all(|(b, p)| b.name() == p.name && b.value.to_bits() == p.value.to_bits());
    if !same {
        return Err(CliError::from(format!(
            "the board's table does not fit {} (another controller or rig?): nothing written",
            path.display()
        )));
    }
    let header = format!(
        "# The parameter table of the {} board, saved by: {}\n",
        kind.name(),
        super::export::invocation()
    );
    let text = header + &saved.update_toml(original)?;
    std::fs::write(out, text).map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    eprintln!(
        "board: wrote {} ({} parameters from the board)",
        out.display(),
        table.len()
    );
    Ok(())
}

/// `rig` with the values of the board's `table` (laid out as `twinrotor_runtime::params`
/// builds it for `kind`).
fn with_table(rig: &Rig, kind: ControllerId, table: &[BoardParam]) -> Result<Rig, CliError> {
    if rig.kind() != kind.plant() {
        return Err(CliError::from(format!(
            "the board runs {}, a controller of the {}; the rig file is a {}",
            kind.name(),
            kind.plant().name(),
            rig.kind().name()
        )));
    }
    // The runtime's own layout readers (`params::lqr::gains`, `params::ccpid::gains`) on the
    // board's values.
    let mut runtime = ParamTable::new(0);
    for p in table {
        if !runtime.push(Param::new(&p.name, &p.unit, p.min, p.max, p.value, p.live)) {
            return Err(CliError::from(
                "the board's table has more entries than a table holds",
            ));
        }
    }
    let not_its = || CliError::from(format!("the board's table is not a {} table", kind.name()));
    // A value the rig file already holds (as the build converts it, `as f32`) keeps its
    // text; a changed one is written as the shortest decimal of the board's `f32`.
    let mut saved = rig.clone();
    match kind {
        ControllerId::Lqr => {
            let (k, ff_gain) = params::lqr::gains(&runtime).ok_or_else(not_its)?;
            let lqr = saved.lqr.as_mut().ok_or("the rig file has no [lqr]")?;
            for (row, board) in lqr.k.iter_mut().zip(k) {
                for (gain, value) in row.iter_mut().zip(board) {
                    *gain = decimal(*gain, value);
                }
            }
            let per_factor = rig
                .trms_params()
                .ok_or("the rig file has no TRMS plant")?
                .gravity_voltage(0.0);
            if ((lqr.k_ff * per_factor) as f32).to_bits() != ff_gain.to_bits() {
                lqr.k_ff = factor_for(ff_gain, per_factor)
                    .ok_or("the board's ff_gain is not a k_ff of this rig's plant")?;
            }
        }
        ControllerId::Ccpid => {
            let (own, cross) = params::ccpid::gains(&runtime).ok_or_else(not_its)?;
            let c = saved.ccpid.as_mut().ok_or("the rig file has no [ccpid]")?;
            for (axis, (own, cross)) in own.iter().zip(&cross).enumerate() {
                let set = |slot: &mut [f64; 2], value: f32| {
                    if let Some(old) = slot.get_mut(axis) {
                        *old = decimal(*old, value);
                    }
                };
                set(&mut c.own_kp, own.kp);
                set(&mut c.own_ki, own.ki);
                set(&mut c.own_kd, own.kd);
                set(&mut c.own_tf, own.tf);
                set(&mut c.cross_kp, cross.kp);
                set(&mut c.cross_ki, cross.ki);
                set(&mut c.cross_kd, cross.kd);
                set(&mut c.cross_tf, cross.tf);
            }
        }
        ControllerId::Fuzzy | ControllerId::Dilqr => {
            if !table.is_empty() {
                return Err(CliError::from(format!(
                    "the {} board has a table this host cannot save",
                    kind.name()
                )));
            }
        }
    }
    Ok(saved)
}

/// `old` if it converts to `value` (`as f32`, the rig file's conversion), else the shortest
/// decimal of `value` (which converts back to it exactly).
fn decimal(old: f64, value: f32) -> f64 {
    if (old as f32).to_bits() == value.to_bits() {
        old
    } else {
        value.to_string().parse().unwrap_or(f64::from(value))
    }
}

/// The `k_ff` whose gain `(k_ff · per_factor) as f32` is `ff_gain` exactly (the rig file's
/// conversion, `twinrotor_rig::Rig::lqr_config`), if one is.
fn factor_for(ff_gain: f32, per_factor: f64) -> Option<f64> {
    // Shortest first: a factor printed with as few digits as still convert back.
    let first = (f64::from(ff_gain) / per_factor)
        .to_string()
        .parse::<f64>()
        .unwrap_or(f64::from(ff_gain) / per_factor);
    for digits in 1..17 {
        let short: f64 = format!("{first:.digits$e}").parse().unwrap_or(first);
        if ((short * per_factor) as f32).to_bits() == ff_gain.to_bits() {
            return Some(short);
        }
    }
    // The quotient is within a few f64 ulps of a factor that converts back exactly.
    let mut candidates = [first; 9];
    for (i, c) in candidates.iter_mut().enumerate().skip(1) {
        let steps = (i as i64 + 1) / 2 * if i % 2 == 0 { 1 } else { -1 };
        *c = f64::from_bits(first.to_bits().wrapping_add_signed(steps));
    }
    candidates
        .into_iter()
        .find(|k| ((k * per_factor) as f32).to_bits() == ff_gain.to_bits())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gain_saves_as_a_factor_that_converts_back_exactly() {
        let per_factor = crate::rig::paper(crate::scenario::PlantKind::Trms)
            .trms_params()
            .unwrap()
            .gravity_voltage(0.0);
        for ff in [0.1f32, 1.0, 2.345_678, 7.5, 13.1] {
            let k = factor_for(ff, per_factor).unwrap();
            assert_eq!((k * per_factor) as f32, ff);
        }
    }

    #[test]
    fn values_keep_their_text_or_take_the_shortest_decimal() {
        assert_eq!(decimal(1.98, 1.98), 1.98);
        assert_eq!(decimal(1.98, 30.0), 30.0);
        assert_eq!(decimal(0.1, 0.2f32), 0.2);
        assert_eq!(decimal(0.1, 0.2f32) as f32, 0.2f32);
    }

    #[test]
    fn assignments_parse_or_say_why() {
        assert_eq!(parse_assignment("k0.th=30").unwrap(), ("k0.th", 30.0));
        for bad in ["k0.th", "k0.th=x", "k0.th=nan", "=1e99"] {
            assert!(parse_assignment(bad).is_err(), "{bad}");
        }
    }
}
