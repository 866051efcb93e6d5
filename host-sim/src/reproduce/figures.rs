//! The papers' simulation figures, redrawn from our runs as SVG (plotters): Taskin Fig. 6–10,
//! TRAS Fig. 6–11. Each figure has the paper's panels stacked (a) over (b), time in s on the
//! x axis, the angle in rad or the motor input (with its unit) on the y axis, and a legend.
//!
//! Long recordings are thinned for drawing by keeping the minimum and maximum of each of
//! [`BUCKETS`] time buckets (so fast oscillations keep their envelope); the tables are always
//! computed from the full recording. The compared controller is drawn first and wider, the
//! proposed one on top, so that both stay visible where they coincide; the legend draws each
//! line as it is plotted (dashed or solid). `taskin-fuzzy-chatter.svg` (ours, not a paper
//! figure) zooms on the fuzzy controller's command in case 1.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;

pub use super::error::DrawError;
use super::evidence::{CHATTER_AT, CHATTER_WINDOW};
use super::paper::{Case, Paper, controller_label};
use super::runs::Runs;
use crate::controllers::ControllerKind;
use crate::scenario;
use crate::tick::Trajectory;

/// Time buckets per drawn series (each contributes its minimum and maximum sample).
pub const BUCKETS: usize = 1200;

/// Width and height of a figure, px.
const SIZE: (u32, u32) = (1000, 760);

const FONT: &str = "sans-serif";

/// Reference: black dashed.
const REFERENCE: RGBColor = RGBColor(0, 0, 0);
/// The papers' proposed controllers (fuzzy, DILQRC): blue.
const PROPOSED: RGBColor = RGBColor(31, 119, 180);
/// The papers' comparison controllers (FF+LQR+PID, CCPIDC): red.
const COMPARED: RGBColor = RGBColor(214, 39, 40);
/// Disturbance: green.
const DISTURBANCE: RGBColor = RGBColor(44, 160, 44);

/// One drawn line.
pub struct Series<'a> {
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Dashed (references) or solid.
    pub dashed: bool,
    /// Line width, px.
    pub width: u32,
    /// Sample times, s.
    pub t: &'a [f64],
    /// Values.
    pub y: &'a [f64],
}

/// One panel (a) or (b).
pub struct Panel<'a> {
    /// Panel caption, e.g. `a) Pitch motion`.
    pub caption: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// The lines, in drawing order (later ones on top).
    pub series: Vec<Series<'a>>,
    /// The y range, when the data's own (padded) range would put the legend over the data.
    pub y_range: Option<(f64, f64)>,
}

/// One figure = one SVG file.
pub struct Figure<'a> {
    /// File name, e.g. `taskin-fig6.svg`.
    pub file: String,
    /// Title at the top.
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel<'a>>,
}

/// What a TRAS figure shows of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shows {
    Response,
    Control,
}

/// Every figure of `papers` from `runs` (figures whose runs are missing are left out).
pub fn figures<'a>(papers: &[Paper], runs: &'a Runs, disturbance: &'a [f64]) -> Vec<Figure<'a>> {
    let mut out = Vec::new();
    for paper in papers {
        match paper {
            Paper::Taskin => {
                out.extend(taskin_response(6, Case::Case1, "Case 1", runs));
                out.extend(taskin_response(7, Case::Case2, "Case 2", runs));
                out.extend(taskin_response(8, Case::Case3, "Case 3", runs));
                out.extend(taskin_fig9(runs, disturbance));
                out.extend(taskin_response(
                    10,
                    Case::Case1Disturbance,
                    "Case 1 under external disturbance",
                    runs,
                ));
                out.extend(taskin_chatter(runs));
            }
            Paper::Tras => {
                for (number, case, shows) in [
                    (6, Case::Step, Shows::Response),
                    (7, Case::Step, Shows::Control),
                    (8, Case::Square, Shows::Response),
                    (9, Case::Square, Shows::Control),
                    (10, Case::Disturbance, Shows::Response),
                    (11, Case::Disturbance, Shows::Control),
                ] {
                    out.extend(tras_figure(number, case, shows, runs));
                }
            }
        }
    }
    out
}

/// The Taskin disturbance signal sampled at the case-1 ticks (for Fig. 9).
pub fn taskin_disturbance_samples(runs: &Runs) -> Vec<f64> {
    let d = scenario::taskin_disturbance();
    runs.get(ControllerKind::Fuzzy, Case::Case1Disturbance)
        .map(|r| r.trajectory.t.iter().map(|&t| d.value(t)).collect())
        .unwrap_or_default()
}

/// Draw every figure into `dir` (in parallel); the paths written.
pub fn write_all(figures: &[Figure], dir: &Path) -> Result<Vec<PathBuf>, DrawError> {
    figures
        .par_iter()
        .map(|f| {
            let path = dir.join(&f.file);
            write_figure(f, &path)?;
            Ok(path)
        })
        .collect()
}

/// Draw one figure to `path` (any directory; the figure's `file` is not used).
pub fn write_figure(figure: &Figure, path: &Path) -> Result<(), DrawError> {
    draw(figure, path).map_err(|source| DrawError {
        shown: path.display().to_string(),
        source,
    })
}

/// Taskin Fig. 6–8 and 10: pitch (a) and yaw (b) of both controllers against the reference.
fn taskin_response<'a>(number: u32, case: Case, what: &str, runs: &'a Runs) -> Option<Figure<'a>> {
    let fuzzy = &runs.get(ControllerKind::Fuzzy, case)?.trajectory;
    let lqr = &runs.get(ControllerKind::Lqr, case)?.trajectory;
    let panel = |axis: usize, caption: &str, y_label: &str| -> Option<Panel<'a>> {
        Some(Panel {
            caption: caption.into(),
            y_label: y_label.into(),
            series: vec![
                reference(fuzzy, axis)?,
                line(ControllerKind::Lqr, COMPARED, lqr, axis, Shows::Response)?,
                line(
                    ControllerKind::Fuzzy,
                    PROPOSED,
                    fuzzy,
                    axis,
                    Shows::Response,
                )?,
            ],
            y_range: None,
        })
    };
    Some(Figure {
        file: format!("taskin-fig{number}.svg"),
        title: format!("Taskin 2014, Fig. {number} (reproduced): {what}: time responses"),
        panels: vec![
            panel(0, "a) Pitch motion", "pitch angle θ (rad)")?,
            panel(1, "b) Yaw motion", "yaw angle ψ (rad)")?,
        ],
    })
}

/// Taskin Fig. 9: the disturbance added to both motor voltages (our choice, see the scenario).
fn taskin_fig9<'a>(runs: &'a Runs, samples: &'a [f64]) -> Option<Figure<'a>> {
    let t = &runs
        .get(ControllerKind::Fuzzy, Case::Case1Disturbance)?
        .trajectory
        .t;
    Some(Figure {
        file: "taskin-fig9.svg".into(),
        title: "Taskin 2014, Fig. 9 (our choice): disturbance applied to each axis".into(),
        panels: vec![Panel {
            caption: "added to the pitch and the yaw motor voltage, ahead of the amplifier limits"
                .into(),
            y_label: "disturbance voltage (V)".into(),
            series: vec![Series {
                label: "disturbance, both motors".into(),
                color: DISTURBANCE,
                dashed: false,
                width: 2,
                t,
                y: samples,
            }],
            // Headroom above the +3 V pulses for the legend.
            y_range: Some((-4.0, 6.5)),
        }],
    })
}

/// The fuzzy controller's command around [`CHATTER_AT`] in case 1: the chatter of the paper's
/// design (documented in the README).
fn taskin_chatter(runs: &Runs) -> Option<Figure<'_>> {
    let run = &runs.get(ControllerKind::Fuzzy, Case::Case1)?.trajectory;
    let lo = run
        .t
        .iter()
        .position(|&t| t >= CHATTER_AT - CHATTER_WINDOW / 2.0)?;
    let hi = run
        .t
        .iter()
        .rposition(|&t| t <= CHATTER_AT + CHATTER_WINDOW / 2.0)?;
    let panel = |axis: usize, caption: &str, y_label: &str| -> Option<Panel<'_>> {
        let y = run.command.get(axis)?.get(lo..=hi)?;
        let (min, max) = y
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let span = (max - min).max(0.1);
        Some(Panel {
            caption: caption.into(),
            y_label: y_label.into(),
            series: vec![Series {
                label: format!(
                    "{}, every 1 ms sample",
                    controller_label(ControllerKind::Fuzzy)
                ),
                color: PROPOSED,
                dashed: false,
                width: 1,
                t: run.t.get(lo..=hi)?,
                y,
            }],
            // Headroom above the chatter for the legend.
            y_range: Some((min - 0.06 * span, max + 0.45 * span)),
        })
    };
    Some(Figure {
        file: "taskin-fuzzy-chatter.svg".into(),
        title: format!(
            "Fuzzy controller, case 1: motor voltages around t = {CHATTER_AT} s (reference held \
             at 1 rad)"
        ),
        panels: vec![
            panel(0, "a) Pitch motor", "pitch motor voltage u_p (V)")?,
            panel(1, "b) Yaw motor", "yaw motor voltage u_y (V)")?,
        ],
    })
}

/// TRAS Fig. 6–11: horizontal (a) and vertical (b) angle or input, both controllers.
fn tras_figure(number: u32, case: Case, shows: Shows, runs: &Runs) -> Option<Figure<'_>> {
    let dilqr = &runs.get(ControllerKind::Dilqr, case)?.trajectory;
    let ccpid = &runs.get(ControllerKind::Ccpid, case)?.trajectory;
    let what = match case {
        Case::Step => "step input",
        Case::Square => "square-wave input",
        _ => "step + 0.2 rad output disturbance at 25 s",
    };
    let title = match shows {
        Shows::Response => format!("TRAS, Fig. {number} (reproduced): responses, {what}"),
        Shows::Control => format!("TRAS, Fig. {number} (reproduced): control signals, {what}"),
    };
    let labels = match shows {
        Shows::Response => ["azimuth angle α_h (rad)", "pitch angle α_v (rad)"],
        Shows::Control => [
            "tail rotor input u_h (normalised, ±1 = ±24 V)",
            "main rotor input u_v (normalised, ±1 = ±24 V)",
        ],
    };
    let panel = |axis: usize, caption: &str| -> Option<Panel<'_>> {
        let mut series = Vec::new();
        if shows == Shows::Response {
            series.push(reference(dilqr, axis)?);
        }
        series.push(line(ControllerKind::Ccpid, COMPARED, ccpid, axis, shows)?);
        series.push(line(ControllerKind::Dilqr, PROPOSED, dilqr, axis, shows)?);
        Some(Panel {
            caption: caption.into(),
            y_label: labels.get(axis)?.to_string(),
            series,
            y_range: None,
        })
    };
    Some(Figure {
        file: format!("tras-fig{number}.svg"),
        title,
        panels: vec![
            panel(0, "a) Horizontal plane")?,
            panel(1, "b) Vertical plane")?,
        ],
    })
}

fn reference(run: &Trajectory, axis: usize) -> Option<Series<'_>> {
    Some(Series {
        label: "reference".into(),
        color: REFERENCE,
        dashed: true,
        width: 1,
        t: &run.t,
        y: run.reference.get(axis)?,
    })
}

fn line(
    kind: ControllerKind,
    color: RGBColor,
    run: &Trajectory,
    axis: usize,
    shows: Shows,
) -> Option<Series<'_>> {
    Some(Series {
        label: controller_label(kind).into(),
        color,
        dashed: false,
        // The compared controller is drawn first and wider, so the proposed one on top leaves
        // it visible as a border where the two coincide.
        width: if color == COMPARED { 4 } else { 2 },
        t: &run.t,
        y: match shows {
            Shows::Response => run.angle.get(axis)?,
            Shows::Control => run.command.get(axis)?,
        },
    })
}

/// The samples to draw: all of them if few, else each bucket's minimum and maximum in time order.
pub fn thin(t: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(y.len());
    let points = t.iter().copied().zip(y.iter().copied()).take(n);
    if n <= 2 * buckets || buckets == 0 {
        return points.collect();
    }
    let per = n.div_ceil(buckets);
    let all: Vec<(f64, f64)> = points.collect();
    let mut out = Vec::with_capacity(2 * buckets + 1);
    for chunk in all.chunks(per) {
        let by_value = |a: &&(f64, f64), b: &&(f64, f64)| a.1.total_cmp(&b.1);
        let (Some(lo), Some(hi)) = (chunk.iter().min_by(by_value), chunk.iter().max_by(by_value))
        else {
            continue;
        };
        let (first, second) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
        out.push(*first);
        if second != first {
            out.push(*second);
        }
    }
    out
}

/// The value range of the panel's lines, padded by 6 % (or the panel's own range).
fn y_range(panel: &Panel) -> (f64, f64) {
    if let Some(range) = panel.y_range {
        return range;
    }
    let values = panel
        .series
        .iter()
        .flat_map(|s| s.y.iter().copied())
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.06).max(0.01);
    (lo - pad, hi + pad)
}

/// The corner of the plot where the legend hides the fewest samples (a box of about 30 % of
/// the width and 30 % of the height).
fn emptiest_corner(
    panel: &Panel,
    (t_start, t_end): (f64, f64),
    (y0, y1): (f64, f64),
) -> SeriesLabelPosition {
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let hidden = |right: bool, upper: bool| {
        panel
            .series
            .iter()
            .flat_map(|s| thin(s.t, s.y, BUCKETS / 4))
            .filter(|&(t, y)| {
                let x = (t - t_start) / (t_end - t_start);
                let h = (y - y0) / (y1 - y0);
                (if right { x > 0.7 } else { x < 0.3 }) && (if upper { h > 0.7 } else { h < 0.3 })
            })
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|&(_, right, upper)| hidden(right, upper))
        .map_or(SeriesLabelPosition::UpperRight, |(p, _, _)| p)
}

/// Dash and gap of dashed lines, px.
const DASH: (u32, u32) = (6, 4);

/// A legend label with room to spare: the SVG backend sizes the legend box from an estimate of
/// the text width that runs short for capitals and `+` (the text is laid out by the viewer's
/// font), so pad with no-break spaces, one per three such characters.
fn legend_label(label: &str) -> String {
    let wide = label
        .chars()
        .filter(|c| c.is_ascii_uppercase() || *c == '+')
        .count();
    let mut s = label.to_string();
    s.extend(std::iter::repeat_n('\u{a0}', wide.div_ceil(3)));
    s
}

use super::error::DrawFailure;

fn draw(figure: &Figure, path: &Path) -> Result<(), DrawFailure> {
    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(&figure.title, (FONT, 20))?;
    let areas = root.split_evenly((figure.panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(&figure.panels) {
        draw_panel(area, panel)?;
    }
    root.present()
}

fn draw_panel(area: &DrawingArea<SVGBackend, Shift>, panel: &Panel) -> Result<(), DrawFailure> {
    let t_start = panel
        .series
        .iter()
        .filter_map(|s| s.t.first().copied())
        .fold(f64::INFINITY, f64::min);
    let t_start = if t_start.is_finite() { t_start } else { 0.0 };
    let t_end = panel
        .series
        .iter()
        .filter_map(|s| s.t.last().copied())
        .fold(0.0, f64::max)
        .max(t_start + 1e-3);
    let (y0, y1) = y_range(panel);
    // Tick labels with as many decimals as the tick spacing (about a tenth of the range) needs,
    // and no "-0.0".
    let digits = (-((y1 - y0) / 10.0).log10().floor()).clamp(0.0, 6.0);
    let decimals = digits as usize;
    let tick = move |v: &f64| {
        let v = if v.abs() < 0.5 * 10f64.powf(-digits) {
            0.0
        } else {
            *v
        };
        format!("{v:.decimals$}")
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, (FONT, 17))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(72)
        .build_cartesian_2d(t_start..t_end, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("time t (s)")
        .y_desc(&panel.y_label)
        .axis_desc_style((FONT, 15))
        .label_style((FONT, 13))
        .y_label_formatter(&tick)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for s in &panel.series {
        let style = ShapeStyle {
            color: s.color.to_rgba(),
            filled: false,
            stroke_width: s.width,
        };
        let points = thin(s.t, s.y, BUCKETS);
        let label = legend_label(&s.label);
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(points, DASH.0, DASH.1, style))?
                .label(label)
                .legend(move |(x, y)| {
                    // The same dashes as the line: 6 on, 4 off, over 24 px.
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (6, 0)], style)
                        + PathElement::new(vec![(10, 0), (16, 0)], style)
                        + PathElement::new(vec![(20, 0), (24, 0)], style)
                });
        } else {
            chart
                .draw_series(LineSeries::new(points, style))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        }
    }
    chart
        .configure_series_labels()
        .position(emptiest_corner(panel, (t_start, t_end), (y0, y1)))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_envelope() {
        let t: Vec<f64> = (0..10_000).map(f64::from).collect();
        // Alternating ±1 with one spike: the envelope and the spike must survive.
        let mut y: Vec<f64> = (0..10_000)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        y[5_001] = 7.0;
        let p = thin(&t, &y, 100);
        assert!(p.len() <= 200);
        assert!(p.windows(2).all(|w| w[0].0 < w[1].0), "time order");
        assert!(p.contains(&(5_001.0, 7.0)));
        assert!(p.iter().filter(|q| q.1 == -1.0).count() >= 99);
        let few = thin(&t[..50], &y[..50], 100);
        assert_eq!(few.len(), 50);
    }
}
