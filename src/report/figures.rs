//! The paper's Figures 2-5: x1..x4 against time, `modified` and `unmodified`,
//! with `ideal` as a thin reference line; for a model known by name, one
//! figure per state in the same style, numbered on from Figure 2. Written as SVG, with the text's
//! font compiled in (no system fonts or libraries needed to build or render).

use crate::config::{Config, ModelKind};
use crate::control::Strategy;
use crate::sim::Trace;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// A trace lacks a column the figure needs.
    #[error("trace of {strategy} has no column {column}")]
    MissingColumn {
        /// The run.
        strategy: Strategy,
        /// The column.
        column: String,
    },
    /// The drawing backend failed (usually: the file could not be written).
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The file.
        path: PathBuf,
        /// What the backend said.
        message: String,
    },
}

/// Vertices drawn per line.
const MAX_POINTS: usize = 2000;

/// Colour and stroke width of a strategy's line.
fn style(s: Strategy) -> ShapeStyle {
    match s {
        Strategy::Ideal => BLACK.stroke_width(1),
        Strategy::Unmodified => RED.stroke_width(2),
        Strategy::Modified => BLUE.stroke_width(2),
        Strategy::Feedback => GREEN.stroke_width(2),
    }
}

/// The figures: their number and the state each plots.
/// The paper's states, in its figures' order.
const PAPER_STATES: [&str; 4] = ["x1", "x2", "x3", "x4"];

/// The states `cfg`'s figures plot: the output point's x1..x4 for the
/// paper's models (every record of theirs has those columns), a named
/// model's own states otherwise.
pub fn figure_states(cfg: &Config) -> Vec<&'static str> {
    match &cfg.model {
        ModelKind::Named(spec) => spec.info.states().iter().map(|v| v.name).collect(),
        _ => PAPER_STATES.to_vec(),
    }
}

/// Figure 2 is the first state's.
fn figures<'a>(states: &[&'a str]) -> impl Iterator<Item = (u32, &'a str)> {
    states.iter().enumerate().map(|(i, s)| (i as u32 + 2, *s))
}

fn figure_path(dir: &Path, fig: u32, state: &str) -> PathBuf {
    dir.join(format!("fig{fig}_{state}.svg"))
}

/// The files [`write_figures`] writes into `dir`.
pub fn figure_paths(dir: &Path, states: &[&str]) -> Vec<PathBuf> {
    figures(states)
        .map(|(fig, state)| figure_path(dir, fig, state))
        .collect()
}

/// Writes `fig2_x1.svg` … `fig5_x4.svg` (or one per state of `states`)
/// into `dir`, one line per run.
/// Returns the files written.
pub fn write_figures(
    dir: &Path,
    states: &[&str],
    runs: &[(Strategy, &Trace)],
) -> Result<Vec<PathBuf>, FigureError> {
    super::fonts();
    let mut written = Vec::new();
    for (fig, state) in figures(states) {
        let path = figure_path(dir, fig, state);
        let draw_err = |e: &dyn std::fmt::Display| FigureError::Draw {
            path: path.clone(),
            message: e.to_string(),
        };
        let mut series = Vec::new();
        for &(strategy, trace) in runs {
            let col = |c: &str| {
                trace.column(c).ok_or_else(|| FigureError::MissingColumn {
                    strategy,
                    column: c.to_string(),
                })
            };
            series.push((strategy, col("t")?, col(state)?));
        }
        let t_max = series
            .iter()
            .flat_map(|s| s.1.last())
            .fold(0.0f64, |a, &b| a.max(b));
        let (lo, hi) = series
            .iter()
            .flat_map(|s| s.2.iter())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        let pad = 0.05 * (hi - lo).max(1e-9);
        let root = SVGBackend::new(&path, (800, 450)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Figure {fig}. Time history of {state}"),
                ("sans-serif", 22),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..t_max, (lo - pad)..(hi + pad))
            .map_err(|e| draw_err(&e))?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(state)
            .draw()
            .map_err(|e| draw_err(&e))?;
        for (strategy, t, v) in &series {
            let st = style(*strategy);
            // At most about MAX_POINTS vertices a line: an 800-pixel plot shows no more.
            let every = t.len().div_ceil(MAX_POINTS).max(1);
            let points = t.iter().copied().zip(v.iter().copied()).step_by(every);
            chart
                .draw_series(LineSeries::new(points, st))
                .map_err(|e| draw_err(&e))?
                .label(strategy.name())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], st));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| draw_err(&e))?;
        root.present().map_err(|e| draw_err(&e))?;
        drop(chart);
        drop(root);
        written.push(path);
    }
    Ok(written)
}
