//! Drawing the live view with ratatui (any backend: the terminal's, or a test buffer).

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Clear, Dataset, GraphType, Paragraph};
use twinrotor_link::{ArmState, Faults};

use super::view::{Level, LiveView, Point, fault_text, format_value};
use crate::pil::exchange::state_name;

const REFERENCE: Color = Color::Yellow;
const ANGLE: Color = Color::Cyan;
const COMMAND: Color = Color::Magenta;

/// The short key help of the bottom line.
const HELP_LINE: &str = "a arm  d disarm  q stop  ↑↓ param  +/- step  e set  ? help";

/// The help overlay.
const HELP: [(&str, &str); 8] = [
    ("a", "arm (the board checks its configuration)"),
    ("d, Space", "disarm: motors off, the run goes on"),
    (
        "q, Esc, Ctrl-C",
        "stop the run (disarm, stop, write outputs)",
    ),
    ("↑ ↓ (k j)", "select a parameter"),
    ("+ -", "selected parameter ± 5 %, within its range"),
    ("e, Enter", "type a value; Enter sends, Esc cancels"),
    ("non-live", "parameters change only while disarmed"),
    ("?", "this help on and off"),
];

impl LiveView {
    /// Draw the view on the whole of `frame`: a header with the arming state and faults, per
    /// axis a chart of the angle against its reference and one of the command over the
    /// window, the parameter table with the selection, the last notice and the key help.
    pub fn draw(&self, frame: &mut Frame) {
        let area = frame.area();
        let shown = self.params.len().max(1) as u16;
        let params_h = shown.min((area.height / 4).max(3)) + 2;
        let [header, faults, charts, params, notice, help] = Layout::vertical([
            Constraint::Length(1),
            Constraint::Length(1),
            Constraint::Min(6),
            Constraint::Length(params_h),
            Constraint::Length(1),
            Constraint::Length(1),
        ])
        .areas(area);
        frame.render_widget(Paragraph::new(self.header_line()), header);
        frame.render_widget(Paragraph::new(self.faults_line()), faults);
        let [left, right] =
            Layout::horizontal([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(charts);
        self.draw_axis(frame, 0, left);
        self.draw_axis(frame, 1, right);
        self.draw_params(frame, params);
        frame.render_widget(Paragraph::new(self.notice_line()), notice);
        frame.render_widget(Paragraph::new(self.bottom_line()), help);
        if self.help {
            draw_help(frame, charts);
        }
    }

    fn header_line(&self) -> Line<'static> {
        let (state, style) = match self.state {
            None => ("waiting", Style::new().fg(Color::Gray)),
            Some(s) => (state_name(s), state_style(s)),
        };
        let mut spans = vec![
            Span::styled(
                format!(" {} ", self.plant.name()),
                Style::new().add_modifier(Modifier::BOLD),
            ),
            Span::raw(format!("{}  ", self.controller.name())),
            Span::styled(format!(" {} ", state.to_uppercase()), style),
        ];
        if let Some(row) = &self.latest {
            spans.push(Span::raw(format!(
                "  t {:.2} s  period {}  answered {}",
                row.t, row.period, self.answered
            )));
        }
        if self.stopping {
            spans.push(Span::styled("  stopping…", Style::new().fg(Color::Yellow)));
        }
        Line::from(spans)
    }

    fn faults_line(&self) -> Line<'static> {
        let now = self.latest.map_or(Faults::NONE, |row| row.answer.faults);
        let bad = now.contains(Faults::FAILSAFE) || now.contains(Faults::INPUT);
        let style = if bad {
            Style::new().fg(Color::Red).add_modifier(Modifier::BOLD)
        } else if now.is_empty() || now == Faults::DISARMED {
            Style::new()
        } else {
            Style::new().fg(Color::Yellow)
        };
        let mut spans = vec![
            Span::raw(" faults "),
            Span::styled(fault_text(now), style),
            Span::raw("   seen "),
            Span::raw(fault_text(self.faults_seen)),
        ];
        if let Some(note) = &self.note {
            spans.push(Span::styled(
                format!("   {note}"),
                Style::new().fg(Color::DarkGray),
            ));
        }
        Line::from(spans)
    }

    fn notice_line(&self) -> Line<'static> {
        match &self.shown {
            None => Line::raw(""),
            Some(shown) => {
                let style = match shown.level {
                    Level::Info => Style::new(),
                    Level::Warn => Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD),
                };
                Line::from(Span::styled(format!(" {}", shown.text), style))
            }
        }
    }

    fn bottom_line(&self) -> Line<'static> {
        match (&self.entry, self.params.get(self.selected)) {
            (Some(typed), Some(row)) => Line::from(vec![
                Span::styled(
                    format!(" {} = {typed}▏", row.param.name),
                    Style::new().add_modifier(Modifier::BOLD),
                ),
                Span::raw(format!(
                    " [{}, {}] {}   Enter send  Esc cancel",
                    format_value(row.param.min),
                    format_value(row.param.max),
                    row.param.unit
                )),
            ]),
            _ => Line::from(Span::styled(
                format!(" {HELP_LINE}"),
                Style::new().fg(Color::DarkGray),
            )),
        }
    }

    /// Axis `i`: the latest values, the angle chart and the command chart.
    fn draw_axis(&self, frame: &mut Frame, i: usize, area: Rect) {
        let name = self.plant.axes()[i];
        let unit = self.plant.input_unit();
        let title = Line::from(vec![
            Span::styled(
                format!(" {name} "),
                Style::new().add_modifier(Modifier::BOLD),
            ),
            Span::styled("ref ", Style::new().fg(REFERENCE)),
            Span::styled("angle ", Style::new().fg(ANGLE)),
            Span::styled(format!("u [{unit}] "), Style::new().fg(COMMAND)),
        ]);
        let block = Block::bordered().title(title);
        let inner = block.inner(area);
        frame.render_widget(block, area);
        if inner.height < 3 || inner.width < 10 {
            return;
        }
        let command_h = (inner.height.saturating_sub(1) / 3).max(2);
        let [values, angles, commands] = Layout::vertical([
            Constraint::Length(1),
            Constraint::Min(2),
            Constraint::Length(command_h),
        ])
        .areas(inner);
        frame.render_widget(Paragraph::new(self.values_line(i)), values);

        let points: Vec<&Point> = self.window.points.iter().collect();
        let series = |f: &dyn Fn(&Point) -> f32| -> Vec<(f64, f64)> {
            points
                .iter()
                .map(|p| (p.t, f64::from(f(p))))
                .filter(|(_, v)| v.is_finite())
                .collect()
        };
        let reference = series(&|p| p.reference[i]);
        let angle = series(&|p| p.angle[i]);
        let command = series(&|p| p.u[i]);
        let x = self.x_bounds();
        let x_labels = [format!("{:.1}", x[0]), format!("{:.1} s", x[1])];

        let y = y_bounds(reference.iter().chain(&angle));
        let chart = Chart::new(vec![dataset(&reference, REFERENCE), dataset(&angle, ANGLE)])
            .x_axis(Axis::default().bounds(x).labels(x_labels))
            .y_axis(Axis::default().bounds(y).labels(y_labels(y)))
            .legend_position(None);
        frame.render_widget(chart, angles);

        let y = y_bounds(command.iter());
        let chart = Chart::new(vec![dataset(&command, COMMAND)])
            .x_axis(Axis::default().bounds(x))
            .y_axis(Axis::default().bounds(y).labels(y_labels(y)))
            .legend_position(None);
        frame.render_widget(chart, commands);
    }

    fn values_line(&self, i: usize) -> Line<'static> {
        let Some(row) = &self.latest else {
            return Line::raw(" no answer yet");
        };
        Line::from(vec![
            Span::styled(
                format!(" {:+.3}", row.reference[i].0),
                Style::new().fg(REFERENCE),
            ),
            Span::styled(
                format!(" {:+.3} rad", row.answer.angle[i]),
                Style::new().fg(ANGLE),
            ),
            Span::styled(
                format!(" {:+.3} {}", row.answer.u[i], self.plant.input_unit()),
                Style::new().fg(COMMAND),
            ),
        ])
    }

    /// The window's time span: from 0 until it fills, then the last `window_s` seconds.
    fn x_bounds(&self) -> [f64; 2] {
        let end = self
            .latest
            .map_or(0.0, |row| row.t)
            .max(self.window.window_s);
        [end - self.window.window_s, end]
    }

    fn draw_params(&self, frame: &mut Frame, area: Rect) {
        let block = Block::bordered().title(" parameters ");
        let inner = block.inner(area);
        frame.render_widget(block, area);
        if self.params.is_empty() {
            frame.render_widget(Paragraph::new(" the board has no parameter table"), inner);
            return;
        }
        let rows = inner.height.max(1) as usize;
        // Scroll so the selection is visible.
        let first = self.selected.saturating_sub(rows - 1);
        let armed = self.state == Some(ArmState::Armed);
        let name_w = self
            .params
            .iter()
            .map(|r| r.param.name.chars().count())
            .max()
            .unwrap_or(0)
            .min(16);
        let lines: Vec<Line> = self
            .params
            .iter()
            .enumerate()
            .skip(first)
            .take(rows)
            .map(|(k, row)| {
                let p = &row.param;
                let selected = k == self.selected;
                let marker = if selected { "▶" } else { " " };
                let mut style = Style::new();
                if !p.live && armed {
                    style = style.fg(Color::DarkGray);
                }
                if selected {
                    style = style.add_modifier(Modifier::REVERSED);
                }
                let mut text = format!(
                    "{marker} {:<name_w$} {:>10} {:<6} [{}, {}] {}",
                    p.name,
                    format_value(p.value),
                    p.unit,
                    format_value(p.min),
                    format_value(p.max),
                    if p.live { "live" } else { "not live" },
                );
                if let Some(sent) = row.pending {
                    text.push_str(&format!("  sent {}", format_value(sent)));
                }
                Line::from(Span::styled(text, style))
            })
            .collect();
        frame.render_widget(Paragraph::new(lines), inner);
    }
}

fn state_style(state: ArmState) -> Style {
    let style = Style::new().add_modifier(Modifier::BOLD);
    match state {
        ArmState::Armed => style.fg(Color::Black).bg(Color::Green),
        ArmState::Disarmed => style.fg(Color::Black).bg(Color::Gray),
        ArmState::Failsafe => style.fg(Color::White).bg(Color::Red),
        ArmState::Checking => style.fg(Color::Black).bg(Color::Yellow),
    }
}

fn dataset(data: &[(f64, f64)], color: Color) -> Dataset<'_> {
    Dataset::default()
        .marker(Marker::Braille)
        .graph_type(GraphType::Line)
        .style(Style::new().fg(color))
        .data(data)
}

/// Bounds of the finite values, widened by 10 % (at least ±0.05 around a constant).
fn y_bounds<'a>(values: impl Iterator<Item = &'a (f64, f64)>) -> [f64; 2] {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, v)| {
        (lo.min(*v), hi.max(*v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return [-1.0, 1.0];
    }
    let pad = ((hi - lo) * 0.1).max(0.05);
    [lo - pad, hi + pad]
}

fn y_labels([lo, hi]: [f64; 2]) -> [String; 2] {
    [format!("{lo:.2}"), format!("{hi:.2}")]
}

fn draw_help(frame: &mut Frame, over: Rect) {
    let width = over.width.min(64);
    let height = over.height.min(HELP.len() as u16 + 2);
    let area = Rect {
        x: over.x + (over.width - width) / 2,
        y: over.y + (over.height - height) / 2,
        width,
        height,
    };
    let lines: Vec<Line> = HELP
        .iter()
        .map(|(key, what)| {
            Line::from(vec![
                Span::styled(
                    format!(" {key:<15}"),
                    Style::new().add_modifier(Modifier::BOLD),
                ),
                Span::raw(*what),
            ])
        })
        .collect();
    frame.render_widget(Clear, area);
    frame.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(" keys (? or Esc closes) ")),
        area,
    );
}
