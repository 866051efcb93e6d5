//! The live view's state: recent periods, the board's state and notices, the parameter table,
//! and what the keys do. No I/O.

use std::collections::VecDeque;

use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use twinrotor_link::{ArmState, Faults, StatusReason};

use crate::controllers::ControllerId;
use crate::pil::console::{Console, Notice, Request};
use crate::pil::exchange::flag_names;
use crate::pil::exchange::state_name;
use crate::pil::params::BoardParam;
use crate::pil::stream::Telemetry;
use crate::scenario::PlantKind;

/// Most points the window keeps (each holds both axes): the charts' horizontal resolution,
/// about twice the braille dots across a 200-column terminal's half.
pub const MAX_POINTS: usize = 300;

/// Fraction of a parameter's value one `+`/`-` changes it by.
const STEP_FRACTION: f32 = 0.05;

/// One kept period of the window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Scenario time, s.
    pub t: f64,
    /// Reference angle per axis, rad.
    pub reference: [f32; 2],
    /// Measured angle per axis, rad (NaN if unread).
    pub angle: [f32; 2],
    /// Motor command per axis, the plant's input unit.
    pub u: [f32; 2],
}

impl Point {
    fn of(row: &Telemetry) -> Self {
        Self {
            t: row.t,
            reference: row.reference.map(|(angle, _)| angle),
            angle: row.answer.angle,
            u: row.answer.u,
        }
    }
}

/// The last `window_s` seconds of periods, at most one point per `window_s / MAX_POINTS`
/// (the first period of each such slot): at most [`MAX_POINTS`] + 1 points for any run length.
#[derive(Clone, Debug)]
pub(super) struct Window {
    pub(super) window_s: f64,
    min_dt: f64,
    pub(super) points: VecDeque<Point>,
}

impl Window {
    fn new(window_s: f64) -> Self {
        let window_s = if window_s.is_finite() && window_s > 0.0 {
            window_s
        } else {
            10.0
        };
        Self {
            window_s,
            min_dt: window_s / MAX_POINTS as f64,
            points: VecDeque::with_capacity(MAX_POINTS + 2),
        }
    }

    fn push(&mut self, point: Point) {
        if let Some(last) = self.points.back() {
            if point.t < last.t {
                // A new run (time went back): start again.
                self.points.clear();
            } else if (point.t / self.min_dt).floor() <= (last.t / self.min_dt).floor() {
                // The slot of the last point kept.
                return;
            }
        }
        self.points.push_back(point);
        let start = point.t - self.window_s;
        while self.points.len() > MAX_POINTS + 1 || self.points.front().is_some_and(|p| p.t < start)
        {
            self.points.pop_front();
        }
    }
}

/// How a notice line reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// What happened, as asked.
    Info,
    /// Refused, here or by the board; nothing changed.
    Warn,
}

/// The line under the charts: the latest answer or refusal.
#[derive(Clone, Debug, PartialEq)]
pub struct Shown {
    /// Its text.
    pub text: String,
    /// Its colour.
    pub level: Level,
}

/// A parameter as the view shows it.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct ParamRow {
    pub(super) param: BoardParam,
    /// A value sent and not answered yet.
    pub(super) pending: Option<f32>,
}

/// What the person at the board sees and asks: implements [`Console`] (requests come from
/// [`key`](Self::key)), draws with [`draw`](Self::draw).
#[derive(Clone, Debug)]
pub struct LiveView {
    pub(super) plant: PlantKind,
    pub(super) controller: ControllerId,
    pub(super) params: Vec<ParamRow>,
    pub(super) selected: usize,
    pub(super) window: Window,
    pub(super) latest: Option<Telemetry>,
    /// The board's arming state: its last Status, then each answer's flags.
    pub(super) state: Option<ArmState>,
    /// Every flag any answer carried.
    pub(super) faults_seen: Faults,
    pub(super) answered: u64,
    pub(super) shown: Option<Shown>,
    requests: VecDeque<Request>,
    /// The exact value being typed, if any.
    pub(super) entry: Option<String>,
    pub(super) help: bool,
    pub(super) stopping: bool,
    /// Shown after the faults (where the telemetry also goes).
    pub(super) note: Option<String>,
}

impl LiveView {
    /// The view of a run of `controller` on `plant`, with the board's parameter table and
    /// charts over the last `window_s` seconds (10 s if not positive).
    pub fn new(
        plant: PlantKind,
        controller: ControllerId,
        params: Vec<BoardParam>,
        window_s: f64,
    ) -> Self {
        Self {
            plant,
            controller,
            params: params
                .into_iter()
                .map(|param| ParamRow {
                    param,
                    pending: None,
                })
                .collect(),
            selected: 0,
            window: Window::new(window_s),
            latest: None,
            state: None,
            faults_seen: Faults::NONE,
            answered: 0,
            shown: None,
            requests: VecDeque::new(),
            entry: None,
            help: false,
            stopping: false,
            note: None,
        }
    }

    /// A short note on the faults line, e.g. where the UDP stream goes
    /// (`"udp → 127.0.0.1:9870"`).
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.note = Some(note.into());
        self
    }

    /// The points the charts draw, oldest first (at most [`MAX_POINTS`] + 1).
    pub fn points(&self) -> impl ExactSizeIterator<Item = &Point> {
        self.window.points.iter()
    }

    /// The board's arming state as last reported (`None` before its first answer).
    pub fn state(&self) -> Option<ArmState> {
        self.state
    }

    /// The parameter table as the board last confirmed it.
    pub fn params(&self) -> impl ExactSizeIterator<Item = &BoardParam> {
        self.params.iter().map(|row| &row.param)
    }

    /// Index in [`params`](Self::params) of the selected parameter.
    pub fn selected(&self) -> usize {
        self.selected
    }

    /// The notice line (the last answer, refusal or key's result).
    pub fn shown(&self) -> Option<&Shown> {
        self.shown.as_ref()
    }

    /// The value being typed after `e`, if any.
    pub fn entry(&self) -> Option<&str> {
        self.entry.as_deref()
    }

    /// Whether `q`, `Esc` or `Ctrl-C` asked the run to end.
    pub fn stopping(&self) -> bool {
        self.stopping
    }

    /// End the run: [`Request::Stop`] once, and no key does anything after it.
    pub(super) fn request_stop(&mut self, why: &str) {
        if !self.stopping {
            self.stopping = true;
            self.entry = None;
            self.requests.push_back(Request::Stop);
            self.show(Level::Info, why.to_string());
        }
    }

    fn show(&mut self, level: Level, text: String) {
        self.shown = Some(Shown { text, level });
    }

    fn armed(&self) -> bool {
        self.state == Some(ArmState::Armed)
    }

    /// What one key does (a key release does nothing; after a stop no key does anything).
    ///
    /// | key | |
    /// |---|---|
    /// | `a` | arm |
    /// | `d`, `Space` | disarm (also while typing a value) |
    /// | (`A`, `D`, `Q` as their lower case: caps lock on) | |
    /// | `q`, `Ctrl-C` | stop the run (also while typing); `Esc` too, unless typing or in help |
    /// | `↑` `↓` (`k` `j`) | select a parameter |
    /// | `+` (`=`) `-` | the selected parameter up or down by 5 % of its value, in its range |
    /// | `e`, `Enter` | type an exact value: digits, `.`, `-`, `e`; `Enter` sends, `Esc` cancels |
    /// | `?` | the help overlay on and off |
    pub fn key(&mut self, key: KeyEvent) {
        if key.kind == KeyEventKind::Release || self.stopping {
            return;
        }
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        match key.code {
            KeyCode::Char('c') if ctrl => return self.request_stop("stop requested (Ctrl-C)"),
            KeyCode::Char('q' | 'Q') => return self.request_stop("stop requested"),
            KeyCode::Char('d' | 'D' | ' ') => {
                self.requests.push_back(Request::Disarm);
                return self.show(Level::Info, "disarm requested".into());
            }
            _ => {}
        }
        if self.entry.is_some() {
            return self.entry_key(key.code);
        }
        match key.code {
            // Esc first closes the help it would be pressed to close.
            KeyCode::Esc if self.help => self.help = false,
            KeyCode::Esc => self.request_stop("stop requested"),
            KeyCode::Char('a' | 'A') => {
                self.requests.push_back(Request::Arm);
                self.show(Level::Info, "arm requested".into());
            }
            KeyCode::Up | KeyCode::Char('k') => self.selected = self.selected.saturating_sub(1),
            KeyCode::Down | KeyCode::Char('j') => {
                self.selected = (self.selected + 1).min(self.params.len().saturating_sub(1));
            }
            KeyCode::Char('+') | KeyCode::Char('=') => self.step(1.0),
            KeyCode::Char('-') | KeyCode::Char('_') => self.step(-1.0),
            // (`changeable` says why not, if not.)
            KeyCode::Char('e') | KeyCode::Enter if self.changeable().is_some() => {
                self.entry = Some(String::new());
            }
            KeyCode::Char('?') | KeyCode::F(1) => self.help = !self.help,
            _ => {}
        }
    }

    /// The selected parameter if it may change now; otherwise says why not.
    fn changeable(&mut self) -> Option<usize> {
        let Some(row) = self.params.get(self.selected) else {
            self.show(Level::Warn, "the board has no parameters".into());
            return None;
        };
        if !row.param.live && self.armed() {
            let text = format!(
                "{} is not live-tunable while armed: disarm (d) to change it",
                row.param.name
            );
            self.show(Level::Warn, text);
            return None;
        }
        Some(self.selected)
    }

    /// The selected parameter by one step up (`sign` 1) or down (-1), clamped to its range.
    fn step(&mut self, sign: f32) {
        let Some(i) = self.changeable() else { return };
        let p = &self.params[i];
        let base = p.pending.unwrap_or(p.param.value);
        let span = p.param.max - p.param.min;
        let step = if base != 0.0 && base.is_finite() {
            STEP_FRACTION * base.abs()
        } else if span.is_finite() && span > 0.0 {
            0.01 * span
        } else {
            0.01
        };
        let target = (base + sign * step).clamp(p.param.min, p.param.max);
        if target == base || !target.is_finite() {
            let (which, bound) = if sign > 0.0 {
                ("maximum", p.param.max)
            } else {
                ("minimum", p.param.min)
            };
            let text = format!("{} is at its {which} {}", p.param.name, format_value(bound));
            return self.show(Level::Warn, text);
        }
        self.set(i, target);
    }

    /// Queue a set of parameter `i` to `value` (checked by the caller).
    fn set(&mut self, i: usize, value: f32) {
        let row = &mut self.params[i];
        row.pending = Some(value);
        self.requests.push_back(Request::Set {
            index: row.param.index,
            value,
        });
        let text = format!("{} = {} sent", row.param.name, format_value(value));
        self.show(Level::Info, text);
    }

    /// A key while typing a value.
    fn entry_key(&mut self, code: KeyCode) {
        let Some(entry) = self.entry.as_mut() else {
            return;
        };
        match code {
            KeyCode::Esc => {
                self.entry = None;
                self.show(Level::Info, "entry cancelled".into());
            }
            KeyCode::Backspace => {
                entry.pop();
            }
            KeyCode::Char(c @ ('0'..='9' | '.' | '-' | '+' | 'e' | 'E')) if entry.len() < 24 => {
                entry.push(c);
            }
            KeyCode::Enter => {
                let typed = entry.trim().to_string();
                self.submit(&typed);
            }
            _ => {}
        }
    }

    /// Send the typed value if it is a number in range; otherwise say why and keep the entry.
    fn submit(&mut self, typed: &str) {
        let Some(i) = self.changeable() else {
            self.entry = None;
            return;
        };
        let p = &self.params[i].param;
        let value = match typed.parse::<f32>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                let text = format!("not a number: {typed:?} (Esc cancels)");
                return self.show(Level::Warn, text);
            }
        };
        if value < p.min || value > p.max {
            let text = format!(
                "{} = {} is outside [{}, {}] (Esc cancels)",
                p.name,
                format_value(value),
                format_value(p.min),
                format_value(p.max)
            );
            return self.show(Level::Warn, text);
        }
        self.entry = None;
        self.set(i, value);
    }

    fn param_name(&self, index: u8) -> String {
        self.params
            .iter()
            .find(|row| row.param.index == index)
            .map_or_else(
                || format!("parameter {index}"),
                |row| row.param.name.clone(),
            )
    }
}

/// A value in at most about 6 significant digits (scientific outside 1e-3..1e5).
pub fn format_value(v: f32) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if !v.is_finite() {
        format!("{v}")
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else {
        let decimals = (4 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

impl Console for LiveView {
    fn next_request(&mut self, _period: usize) -> Option<Request> {
        self.requests.pop_front()
    }

    fn telemetry(&mut self, row: &Telemetry) {
        self.window.push(Point::of(row));
        self.state = Some(row.state());
        self.faults_seen |= row.answer.faults;
        self.answered += 1;
        self.latest = Some(*row);
    }

    fn notice(&mut self, notice: &Notice) {
        match *notice {
            Notice::Status(status) => {
                self.state = Some(status.state);
                let mut text = format!("board: {}", state_name(status.state));
                if status.reason != StatusReason::NONE {
                    text = format!("{text} ({})", status.reason.as_str());
                }
                let level = match status.state {
                    ArmState::Failsafe => Level::Warn,
                    _ if status.reason != StatusReason::NONE => Level::Warn,
                    _ => Level::Info,
                };
                self.show(level, text);
            }
            Notice::Accepted {
                index,
                value,
                checksum,
            } => {
                if let Some(row) = self.params.iter_mut().find(|r| r.param.index == index) {
                    row.param.value = value;
                    row.pending = None;
                }
                let text = format!(
                    "{} = {} accepted (checksum {checksum:#010x})",
                    self.param_name(index),
                    format_value(value)
                );
                self.show(Level::Info, text);
            }
            Notice::Refused { index, reason } => {
                let sent = self
                    .params
                    .iter_mut()
                    .find(|r| r.param.index == index)
                    .and_then(|row| row.pending.take());
                let value = sent.map_or_else(String::new, |v| format!(" = {}", format_value(v)));
                let text = format!(
                    "{}{value} refused: {}",
                    self.param_name(index),
                    reason.as_str()
                );
                self.show(Level::Warn, text);
            }
        }
    }
}

/// The fault names of `faults`, or `-` for none.
pub(super) fn fault_text(faults: Faults) -> String {
    if faults.is_empty() {
        "-".into()
    } else {
        flag_names(faults)
    }
}
