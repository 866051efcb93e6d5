//! The output directory's `README.md`: the readings of each paper used (with links to the
//! code that implements them), the run settings, the Taskin disturbance verdict, and a one-line
//! reason for every cell off by more than 5 %.

use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

use super::Reproduction;
use super::paper::{Case, Paper, Table, controller_label};
use super::reason::ReasonKind;
use super::tables::{OFF_PCT, ZERO_TOLERANCE, reason_line};
use crate::controllers::ControllerKind;
use crate::scenario::{
    TASKIN_PULSE_COUNT, TASKIN_PULSE_FIRST, TASKIN_PULSE_PERIOD, TASKIN_PULSE_VOLTS,
    TASKIN_PULSE_WIDTH,
};

/// The workspace root this binary was built from.
fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().unwrap_or(manifest).to_path_buf()
}

/// How `dir` reaches the workspace root in a Markdown link: relative (`../`) when `dir` is
/// inside the workspace, else the root's absolute path.
pub fn link_prefix(dir: &Path) -> String {
    let root = workspace_root();
    let (Ok(dir), Ok(root)) = (dir.canonicalize(), root.canonicalize()) else {
        return format!("{}/", root.display());
    };
    match dir.strip_prefix(&root) {
        Ok(inside) => {
            let depth = inside
                .components()
                .filter(|c| matches!(c, Component::Normal(_)))
                .count();
            "../".repeat(depth)
        }
        Err(_) => format!("{}/", root.display()),
    }
}

/// A Markdown link to a repository path.
fn code(prefix: &str, path: &str) -> String {
    format!("[`{path}`]({prefix}{path})")
}

/// How a table was computed, printed above it.
pub fn table_notes(table: Table) -> String {
    match table {
        Table::Taskin4 => "Ours: `twinrotor-sim run --controller fuzzy|lqr --scenario \
             taskin-case1|2|3` (1 ms control period, one RK4 step per period, 80 s). As in the \
             paper, the step characteristics come from the first 20 s (samples with t < 20 s): \
             rise time = from the step to 90 % of it, settling band 5 %, steady-state error = \
             |r - y| at the last sample before 20 s relative to 1 rad, MSE = mean of (r - y)² \
             over those samples. The paper's \"–\" for the fuzzy overshoot reads as 0 (\"there \
             are no overshoots\"); the other \"–\" are axes without a step."
            .into(),
        Table::Tras3 | Table::Tras4 | Table::Tras5 | Table::Tras6 => {
            let run = match table {
                Table::Tras5 => {
                    "`tras-square`: 0.8 rad 0.025 Hz horizontal, 0.3 rad 0.03 Hz vertical \
                     square waves, 80 s (our choice: the paper gives no run length)"
                }
                Table::Tras6 => {
                    "`tras-disturbance`: the step with a 0.2 rad step disturbance at 25 s in \
                     both planes, added to the plant output (the measured and the controlled \
                     angle), 50 s (the paper gives no run length)"
                }
                _ => {
                    "`tras-step`: 0.8 rad horizontal, 0.3 rad vertical, 50 s (the paper gives no run length)"
                }
            };
            format!(
                "Ours: {run}; 10 ms control period (the paper's fixed step), one RK4 step per \
                 period, metrics over the whole run: RT from 10 % to 90 % of the step, ST into \
                 the 5 % band, OV in % of the step, IAE = ∫|r - y| dt, IAC = ∫|u| dt, TV = \
                 Σ|Δu| (Eq. 36-38, u normalised to [-1, 1]). CCPIDC (ours) is the project's own \
                 cross-coupled PID, compared with the paper's INTECO CCPIDC values (its gains are \
                 unpublished)."
            )
        }
    }
}

/// The README text for a reproduction written to `dir`, listing `files` (names in `dir`).
pub fn readme(rep: &Reproduction, dir: &Path, files: &[String]) -> String {
    let p = link_prefix(dir);
    let which = match rep.papers.as_slice() {
        [Paper::Taskin] => "taskin",
        [Paper::Tras] => "tras",
        _ => "all",
    };
    let counts = rep.counts();
    let off: Vec<_> = rep.rows.iter().filter(|r| r.is_off()).collect();
    let mut s = format!(
        "# Reproduction of the papers' simulation results\n\n\
         Written by `twinrotor-sim reproduce {which}` from this repository's code: every number \
         and figure here is recomputed by the simulator; only the papers' printed table values \
         are data, in {paper_data} (with the reason for each known difference next to them).\n\n\
         {n} cells compared: **{within} within {OFF_PCT} %** of the paper's value, **{explained} \
         explained** (off by more than {OFF_PCT} %, or more than {ZERO_TOLERANCE} in its unit \
         where the paper's value is 0, with a reason whose claim this run checked), **{unexplained} \
         unexplained**. Each reason names its kind; every number it quotes is computed by this \
         reproduction ({reasons}, {evidence}), and the tests fail when one moves by more than \
         1 % or a claim no longer holds. The reasons are listed at the end.\n\n",
        paper_data = code(&p, "host-sim/src/reproduce/paper.rs"),
        reasons = code(&p, "host-sim/src/reproduce/reasons.rs"),
        evidence = code(&p, "host-sim/src/reproduce/evidence.rs"),
        n = counts.compared,
        within = counts.within,
        explained = counts.explained,
        unexplained = counts.unexplained,
    );
    s += "## Files\n\n";
    for f in files {
        let _ = writeln!(s, "- [`{f}`]({f}): {}", describe(f));
    }
    s += "\n";
    if rep.papers.contains(&Paper::Taskin) {
        taskin_section(&mut s, rep, &p);
    }
    if rep.papers.contains(&Paper::Tras) {
        tras_section(&mut s, &p);
    }
    s += "## Runs\n\n| case | scenario | controller | control period (s) | length (s) |\n\
          |---|---|---|---|---|\n";
    for (key, result) in rep.runs.iter() {
        let _ = writeln!(
            s,
            "| {} | `{}` | {} | {} | {} |",
            key.case.label(),
            key.case.scenario(),
            controller_label(key.controller),
            result.report.dt,
            result.report.duration
        );
    }
    let _ = write!(
        s,
        "\n## Cells off by more than {OFF_PCT} %\n\nBy kind of reason: "
    );
    let kinds: Vec<String> = ReasonKind::ALL
        .iter()
        .map(|&k| {
            let n = off
                .iter()
                .filter(|r| r.reason.is_some_and(|x| x.kind() == k))
                .count();
            format!("{} {n}", k.label())
        })
        .collect();
    s += &kinds.join(", ");
    s += ".\n\n| table | quantity | case | axis | controller | paper | ours | difference | reason |\n\
          |---|---|---|---|---|---|---|---|---|\n";
    for r in &off {
        let _ = writeln!(
            s,
            "| {} {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.table.paper().id(),
            r.table.number(),
            r.quantity.label(),
            r.case.label(),
            r.axis,
            controller_label(r.controller),
            r.printed.shown(),
            r.ours_shown(),
            r.difference_shown(),
            reason_line(r)
        );
    }
    s
}

fn describe(file: &str) -> String {
    let kind = if file.ends_with(".csv") {
        "CSV"
    } else {
        "Markdown"
    };
    match file {
        "taskin-fig6.svg" => "Taskin Fig. 6, case 1: pitch and yaw responses".into(),
        "taskin-fig7.svg" => "Taskin Fig. 7, case 2: pitch and yaw responses".into(),
        "taskin-fig8.svg" => "Taskin Fig. 8, case 3: pitch and yaw responses".into(),
        "taskin-fig9.svg" => "Taskin Fig. 9: the disturbance we apply (our choice)".into(),
        "taskin-fig10.svg" => "Taskin Fig. 10, case 1 under the disturbance".into(),
        "taskin-fuzzy-chatter.svg" => {
            "ours: the fuzzy controller's motor voltages around t = 15 s in case 1 (chatter)".into()
        }
        "tras-fig6.svg" => "TRAS Fig. 6: step responses".into(),
        "tras-fig7.svg" => "TRAS Fig. 7: control signals, step".into(),
        "tras-fig8.svg" => "TRAS Fig. 8: square-wave responses".into(),
        "tras-fig9.svg" => "TRAS Fig. 9: control signals, square wave".into(),
        "tras-fig10.svg" => "TRAS Fig. 10: step responses with the output disturbance".into(),
        "tras-fig11.svg" => "TRAS Fig. 11: control signals with the output disturbance".into(),
        f if f.starts_with("taskin-disturbance") => {
            format!("{kind}: case 1 with vs without the disturbance (Fig. 9/10)")
        }
        f if f.starts_with("taskin-table4") => format!("{kind}: Taskin Table 4, paper vs ours"),
        f if f.starts_with("tras-table") => {
            let n = f
                .trim_start_matches("tras-table")
                .chars()
                .next()
                .unwrap_or('?');
            format!("{kind}: TRAS Table {n}, paper vs ours")
        }
        _ => String::new(),
    }
}

fn taskin_section(s: &mut String, rep: &Reproduction, p: &str) {
    let _ = write!(
        s,
        "## Taskin 2014 (TRMS): readings used\n\n\
         - **Plant**, Eq. 1-2 with Table 1 (Quanser 2-DOF helicopter): inertias `J + m l²` as in \
         the appendix's (a.5), Eq. 2's `sin ψ` read as `sin θ`, amplifier limits ±24 V (pitch) / \
         ±15 V (yaw) as saturation, RK4 at the 1 ms control period: {trms}.\n\
         - **Fuzzy controller**, Section 3, Tables 2-3: error `e = y - r` (with `r - y` the printed \
         rule table drives the plant away), `λ = ė + α e` in physical units, then `λ_N = SF1 λ`, \
         `ė_N = SF2 ė`, `e_N = SF3 e` clamped to [-1, 1] (Eq. 4-6), `u = SF4 u_N` (Eq. 7) then \
         saturated; Fig. 5 is not in the text, so the membership functions are triangles N, Z, P \
         at -1, 0, 1 (inputs) and NB..PB at -1..1 in steps of 0.5 (output); min/min/max, exact \
         centroid; no gravity feed-forward: {fuzzy}.\n\
         - **FF+LQR+PID**, appendix (a.11)-(a.14): LQR with (a.13)'s weights on (a.5) \
         (reproduces (a.14)), integral of `x_d - x`, gravity feed-forward `m g l cos θ_d / K_pp`: \
         {lqr}, gains from {design}. The runs use (a.14)'s printed 3-digit gain; the unrounded \
         design reproduces the paper's steady-state errors more closely (see the reasons below), \
         so the paper evidently simulated with it.\n\
         - **References**, Section 4: +1 rad on [0, 20) s, -1 rad on [20, 40) s, then \
         `sin(2π 0.025 t)`; case 1 both axes, case 2 pitch only, case 3 yaw only: {signal}, \
         {scenario}.\n\
         - **Table 4 conventions**: step characteristics from the first 20 s; \"rise time\" = from \
         the step to 90 %; settling band 5 %; steady-state error `|r - y|` just before 20 s \
         relative to 1 rad; MSE over the first 20 s: {metrics}.\n\
         - **Disturbance (Fig. 9)**: the paper gives no formula. Ours (documented choice, \
         `taskin_disturbance` in {scenario}): rectangular pulses of ±{v} V, {w} s long, every \
         {per} s from {first} s ({count} pulses, alternating +, -, ...), added to both motor \
         voltages ahead of the amplifier limits (the \"forward path\" of both loops).\n\n",
        trms = code(p, "crates/plant/src/trms.rs"),
        fuzzy = code(p, "crates/core/src/fuzzy/controller.rs"),
        lqr = code(p, "crates/core/src/lqr.rs"),
        design = code(p, "crates/design/src/papers.rs"),
        signal = code(p, "host-sim/src/signal.rs"),
        scenario = code(p, "host-sim/src/scenario.rs"),
        metrics = code(p, "host-sim/src/metrics.rs"),
        v = TASKIN_PULSE_VOLTS,
        w = TASKIN_PULSE_WIDTH,
        per = TASKIN_PULSE_PERIOD,
        first = TASKIN_PULSE_FIRST,
        count = TASKIN_PULSE_COUNT,
    );
    chatter_section(s, rep);
    if let Some(d) = &rep.disturbance {
        let _ = write!(
            s,
            "### Disturbance rejection (Fig. 9/10)\n\n\
             The paper: \"While the LQR based controller is affected by the disturbance, the \
             proposed controller [...] preserves the tracking without any distortion.\" The \
             paper gives no formula for its disturbance, so the claim is checked under two \
             independent readings: our voltage pulses (above; the Fig. 9/10 runs) and a \
             constant load torque on the beam after the amplifiers, of the size the pulses' \
             voltage gives on each motor, from {load_from} s on (a weight hung on the beam, \
             which the saturation cannot clip). Case 1 with and without each \
             ([`taskin-disturbance.md`](taskin-disturbance.md)):\n\n\
             {}\n\n",
            d.verdict(),
            load_from = super::disturbance::LOAD_FROM,
        );
    }
}

/// The fuzzy controller's chatter, with the numbers of this run and the zoomed figure.
fn chatter_section(s: &mut String, rep: &Reproduction) {
    let Some(t) = rep.evidence.taskin.as_ref() else {
        return;
    };
    let [p, y] = &t.chatter;
    let lqr_tv = rep
        .runs
        .get(ControllerKind::Lqr, Case::Case1)
        .map(|r| r.report.axes.map(|m| m.tv));
    let lqr = lqr_tv.map_or_else(String::new, |[a, b]| {
        format!(" (the FF+LQR+PID's: {a:.0} V and {b:.0} V)")
    });
    let _ = write!(
        s,
        "### The fuzzy controller's command chatters\n\n\
         The paper's fuzzy design is kept as the default, and its command alternates from one \
         control period to the next on a held reference. In case 1 around t = {at} s (reference \
         held at 1 rad, the step long settled) the pitch motor voltage jumps between {p_min:.1} \
         and {p_max:.1} V and the yaw motor voltage between {y_min:.1} and {y_max:.1} V, the \
         change reversing its sign in {p_rev:.0} % (pitch) and {y_rev:.0} % (yaw) of the 1 ms \
         periods ([`taskin-fuzzy-chatter.svg`](taskin-fuzzy-chatter.svg)). Over Table 4's first \
         20 s this makes the TV (Σ|Δu|, as `twinrotor-sim run --json` reports it) \
         {p_tv:.0} V on pitch and {y_tv:.0} V on yaw{lqr}. The plant filters it: the angles \
         move by {p_ripple:.1e} rad and {y_ripple:.1e} rad peak to peak meanwhile. On a rig, \
         such a command wears the motors and amplifiers; smoothing it (a boundary layer around \
         the switching, or a filtered output) would depart from the paper's design, which the \
         reproduction keeps.\n\n",
        at = super::evidence::CHATTER_AT,
        p_min = p.min,
        p_max = p.max,
        y_min = y.min,
        y_max = y.max,
        p_rev = p.reversals_pct,
        y_rev = y.reversals_pct,
        p_tv = p.tv_first_20s,
        y_tv = y.tv_first_20s,
        p_ripple = p.angle_ripple,
        y_ripple = y.angle_ripple,
    );
}

fn tras_section(s: &mut String, p: &str) {
    let _ = write!(
        s,
        "## Al-Haddad & Wahid (TRAS): readings used\n\n\
         - **Plant**, Eq. 1-10 with Table 1: rotor states are momenta `I ω` (reproduces Eq. 11 \
         entry by entry), the coupling terms and gravity of the INTECO model family that Table 1 \
         matches, dissipative friction; Eq. 10 as printed is non-monotone (the main rotor runs \
         away for any sustained u_v > 0.322), so its linear part is used: {tras}.\n\
         - **DILQRC**, Eq. 18-35 with Table 2: designed, as in the paper, on the printed Eq. 11/12 \
         matrices; Table 2 prints Q as 3x3 for a 4-state design, read as `diag(q, 0, 0, q)` (q on \
         the angle and the integral state: `diag(q, 0, 0, 0)` gives K_e = 0, no tracking); \
         Luenberger observers at 5x (horizontal) and 0.25x (vertical) the controller poles, fed \
         the saturated input; back-calculation anti-windup Eq. 30-35; ZOH at 10 ms: {dilqr}, \
         {design}, {controllers}.\n\
         - **CCPIDC**: the paper's is INTECO's, structure and gains unpublished. Ours, labelled \
         *CCPIDC (ours)*, is the project's cross-coupled PID (a PID per own axis plus one per \
         cross path): {pid}. Its cells are compared with the paper's INTECO values for \
         orientation only.\n\
         - **Runs**: 10 ms control period (the paper simulates at a fixed 0.01 s step; we use RK4, \
         one step per period, where the paper used ode5). The paper gives no run length: 50 s for \
         the step runs, 80 s for the square waves (our choice: two periods of the horizontal \
         wave): {scenario}.\n\
         - **Disturbance (Table 6, Fig. 10/11)**: a 0.2 rad step at 25 s in both planes, added to \
         the plant output: the angle the controller measures and the angle the metrics count both \
         include it; the plant itself is not pushed (scenario `tras-disturbance`).\n\
         - **Metrics**: RT 10-90 %, ST 5 % band, OV % of the step (Section 8), IAE/IAC/TV Eq. \
         36-38 over the whole run: {metrics}.\n\n",
        tras = code(p, "crates/plant/src/tras.rs"),
        dilqr = code(p, "crates/core/src/dilqr.rs"),
        design = code(p, "crates/design/src/papers.rs"),
        controllers = code(p, "host-sim/src/controllers.rs"),
        pid = code(p, "crates/core/src/pid.rs"),
        scenario = code(p, "host-sim/src/scenario.rs"),
        metrics = code(p, "host-sim/src/metrics.rs"),
    );
}
