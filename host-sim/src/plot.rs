//! `--plot FILE.svg` of `run`, `pil` and `hil`: per axis the angle against its reference and
//! the motor command, with units, drawn by the reproduction's plotting code
//! ([`crate::reproduce::figures`]).
//!
//! A run is recorded for the plot with at most [`MAX_PLOTTED_TICKS`] ticks, so memory stays
//! bounded for any run length: when the recording is full, every other tick is dropped and from
//! then on only every second (fourth, …) tick is kept (the title says so). Every built-in
//! scenario fits whole.

use std::path::Path;

use plotters::style::RGBColor;

use crate::reproduce::figures::{DrawError, Figure, Panel, Series, write_figure};
use crate::scenario::PlantKind;
use crate::tick::{SinkError, Tick, TickSink, Trajectory};

/// Most ticks a plot records (200 s at 1 kHz; 17.6 MB).
pub const MAX_PLOTTED_TICKS: usize = 200_000;

/// Records a run for its plot, at most [`MAX_PLOTTED_TICKS`] ticks (module docs).
#[derive(Debug)]
pub struct PlotRecorder {
    every: usize,
    seen: usize,
    /// The recorded ticks.
    pub trajectory: Trajectory,
}

impl Default for PlotRecorder {
    fn default() -> Self {
        Self::new()
    }
}

impl PlotRecorder {
    /// An empty recorder that keeps every tick until it is full.
    pub fn new() -> Self {
        Self {
            every: 1,
            seen: 0,
            trajectory: Trajectory::default(),
        }
    }

    /// Every how many ticks one is kept.
    pub fn every(&self) -> usize {
        self.every
    }

    /// Keep the even-numbered recorded ticks only.
    fn halve(&mut self) {
        let halve = |v: &mut Vec<f64>| {
            let mut k = 0;
            v.retain(|_| {
                k += 1;
                k % 2 == 1
            });
        };
        let t = &mut self.trajectory;
        halve(&mut t.t);
        for i in 0..2 {
            for v in [
                &mut t.reference[i],
                &mut t.reference_rate[i],
                &mut t.angle[i],
                &mut t.rate[i],
                &mut t.command[i],
                &mut t.measured[i],
            ] {
                halve(v);
            }
        }
        self.every *= 2;
    }
}

impl TickSink for PlotRecorder {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        if self.seen.is_multiple_of(self.every) {
            if self.trajectory.len() == MAX_PLOTTED_TICKS {
                self.halve();
            }
            if self.seen.is_multiple_of(self.every) {
                self.trajectory.record(tick)?;
            }
        }
        self.seen += 1;
        Ok(())
    }
}

/// Draw `run` of a `plant` to `path`: four panels, each axis' angle with its reference, then
/// each axis' command. `title` heads the figure.
pub fn plot_run(
    path: &Path,
    plant: PlantKind,
    run: &Trajectory,
    title: &str,
) -> Result<(), DrawError> {
    const REFERENCE: RGBColor = RGBColor(0, 0, 0);
    const ANGLE: RGBColor = RGBColor(31, 119, 180);
    const COMMAND: RGBColor = RGBColor(214, 39, 40);
    let axes = plant.axes();
    let unit = match plant {
        PlantKind::Trms => "V",
        PlantKind::Tras => "normalised, ±1 = ±24 V",
    };
    let letters = ["a", "b", "c", "d"];
    let mut panels = Vec::new();
    for (i, axis) in axes.iter().enumerate() {
        panels.push(Panel {
            caption: format!("{}) {axis} angle", letters[i]),
            y_label: format!("{axis} (rad)"),
            series: vec![
                Series {
                    label: "reference".into(),
                    color: REFERENCE,
                    dashed: true,
                    width: 1,
                    t: &run.t,
                    y: &run.reference[i],
                },
                Series {
                    label: "angle".into(),
                    color: ANGLE,
                    dashed: false,
                    width: 2,
                    t: &run.t,
                    y: &run.angle[i],
                },
            ],
            y_range: None,
        });
    }
    for (i, axis) in axes.iter().enumerate() {
        panels.push(Panel {
            caption: format!("{}) {axis} motor command", letters[2 + i]),
            y_label: format!("u_{axis} ({unit})"),
            series: vec![Series {
                label: "command".into(),
                color: COMMAND,
                dashed: false,
                width: 1,
                t: &run.t,
                y: &run.command[i],
            }],
            y_range: None,
        });
    }
    let figure = Figure {
        file: String::new(),
        title: title.into(),
        panels,
    };
    write_figure(&figure, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{RunOptions, Setup};

    #[test]
    fn recorder_is_bounded_and_keeps_short_runs_whole() {
        let record = |n: u32| {
            let mut recorder = PlotRecorder::new();
            for k in 0..n {
                let tick = Tick {
                    t: f64::from(k),
                    angle: [f64::from(k), 0.0],
                    ..Tick::default()
                };
                recorder.record(&tick).unwrap();
            }
            recorder
        };
        let short = record(MAX_PLOTTED_TICKS as u32);
        assert_eq!(
            (short.trajectory.len(), short.every()),
            (MAX_PLOTTED_TICKS, 1)
        );
        // 2.5 x full: halved twice, every 4th tick, evenly spaced from the first.
        let long = record(5 * MAX_PLOTTED_TICKS as u32 / 2);
        assert_eq!(long.every(), 4);
        assert!(long.trajectory.len() <= MAX_PLOTTED_TICKS);
        assert_eq!(long.trajectory.len(), 5 * MAX_PLOTTED_TICKS / 8);
        let t = &long.trajectory.t;
        assert!(t.windows(2).all(|w| w[1] - w[0] == 4.0));
        assert_eq!(long.trajectory.angle[0], *t);
    }

    /// The SVG has the four panels with their units and one line per angle and command.
    #[test]
    fn plot_of_a_run_has_angles_references_and_commands_with_units() {
        let options = RunOptions::new(PlantKind::Tras).with("ccpid", "tras-step");
        let mut setup = Setup::new(&options).unwrap();
        setup.config.duration = 2.0;
        let mut recorder = PlotRecorder::new();
        setup.metrics(&setup.plant, &mut recorder).unwrap();
        let path = std::env::temp_dir().join(format!("plot-run-{}.svg", std::process::id()));
        plot_run(&path, PlantKind::Tras, &recorder.trajectory, "test run").unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        for text in [
            "test run",
            "a) horizontal angle",
            "b) vertical angle",
            "c) horizontal motor command",
            "d) vertical motor command",
            "horizontal (rad)",
            "u_vertical (normalised, ±1 = ±24 V)",
            "time t (s)",
        ] {
            assert!(svg.contains(text), "missing '{text}'");
        }
        // One solid line per angle and per command, each with its legend mark.
        assert_eq!(svg.matches("stroke=\"#1F77B4\"").count(), 2 + 2, "angles");
        assert_eq!(svg.matches("stroke=\"#D62728\"").count(), 2 + 2, "commands");
    }
}
