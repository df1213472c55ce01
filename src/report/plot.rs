//! `rhcd plot`: one picture of a recorded run, from any CSV rhcd writes
//! rows to (`simulate --out`, `run --record`, `plant --record`). Left, the
//! regulated point's path in the plane with the set points it was sent to;
//! right, every other column against time, in its unit, with the config's
//! bounds and the set point it is regulated to ([`super::plot_labels`]).
//! PNG or SVG by the file's extension; the text is drawn with a font
//! compiled into the binary, so a machine without fonts draws the same
//! picture.

use super::axes::{range, time_range};
use super::fonts;
use super::plot_labels::{Bound, Labels, PlotConfig};
use super::record::Record;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// Why a record could not be plotted.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The record could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The record.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The record is not a regular file, or is larger than a record
    /// [`super::record::MAX_RECORD_BYTES`] is read.
    #[error("cannot plot {path}: {reason}")]
    Refused {
        /// The record.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The record is not rows of numbers under a header with `t`, has more
    /// columns than a picture has panels for, or a value past what an axis
    /// shows.
    #[error("{path}:{line}: {message}")]
    Record {
        /// The record.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The output's extension names no format rhcd writes.
    #[error("{path}: {}; the picture is written as .png or .svg", match extension {
        Some(e) => format!("cannot write .{e}"),
        None => "no extension".to_string(),
    })]
    Format {
        /// The output.
        path: PathBuf,
        /// Its extension, if it has one.
        extension: Option<String>,
    },
    /// The record lacks a state of the config's model.
    #[error(
        "{path} has no column {missing}, a state of model {kind}: it was made with another config than {config}"
    )]
    OtherModel {
        /// The record.
        path: PathBuf,
        /// The config's name.
        config: String,
        /// Its model's kind.
        kind: &'static str,
        /// The state the record lacks.
        missing: &'static str,
    },
    /// The drawing backend failed (usually: the file could not be written).
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The output.
        path: PathBuf,
        /// What the backend said.
        message: String,
    },
}

/// Picture size, pixels.
const SIZE: (u32, u32) = (1400, 900);
/// Vertices drawn per line: a panel a few hundred pixels wide shows no more.
const MAX_POINTS: usize = 1500;
/// The colour of a bound's line: apart from the curves' blue and the set
/// points' red.
const BOUND: RGBColor = RGBColor(230, 120, 0);

/// The picture formats, by the output's extension.
enum Format {
    Png,
    Svg,
}

impl Format {
    /// `out`'s format, its extension read in any case.
    fn of(out: &Path) -> Result<Self, PlotError> {
        let extension = out.extension().map(|e| e.to_string_lossy().into_owned());
        match extension.as_deref().map(str::to_ascii_lowercase).as_deref() {
            Some("png") => Ok(Self::Png),
            Some("svg") => Ok(Self::Svg),
            _ => Err(PlotError::Format {
                path: out.to_owned(),
                extension,
            }),
        }
    }
}

/// Reads the record at `csv` and writes its picture to `out` (PNG or SVG,
/// by the extension). With `config`, the one the record was made with, the
/// picture is titled by its name and shows each column's unit, the bounds
/// and the set points; without, the record's own names.
pub fn plot_record(
    csv: &Path,
    out: &Path,
    config: Option<PlotConfig<'_>>,
) -> Result<(), PlotError> {
    let format = Format::of(out)?;
    let record = Record::read(csv)?;
    let file = csv
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let labels = Labels::new(&record.names, &file, config).map_err(|e| PlotError::OtherModel {
        path: csv.to_owned(),
        config: config.map_or(String::new(), |c| c.name.to_string()),
        kind: e.kind,
        missing: e.missing,
    })?;
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: out.to_owned(),
        message: e.to_string(),
    };
    fonts();
    match format {
        Format::Png => {
            let root = BitMapBackend::new(out, SIZE).into_drawing_area();
            draw(&root, &record, &labels).map_err(|e| draw_err(&e))?;
            root.present().map_err(|e| draw_err(&e))
        }
        Format::Svg => {
            let root = SVGBackend::new(out, SIZE).into_drawing_area();
            draw(&root, &record, &labels).map_err(|e| draw_err(&e))?;
            root.present().map_err(|e| draw_err(&e))
        }
    }
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// The whole picture on `root`.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    record: &Record,
    labels: &Labels,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(&labels.title, ("sans-serif", 24))?;
    let (note, root) = root.split_vertically(22);
    let centre = Pos::new(HPos::Center, VPos::Top);
    note.draw(&Text::new(
        labels.note.clone(),
        (SIZE.0 as i32 / 2, 0),
        ("sans-serif", 15)
            .into_font()
            .color(&BLACK.mix(0.7))
            .pos(centre),
    ))?;
    let point = record.point_columns();
    let (left, right) = if point.is_some() {
        root.split_horizontally(SIZE.0 * 2 / 5)
    } else {
        root.split_horizontally(0)
    };
    if let Some((px, py)) = point {
        draw_path(&left, record, labels, px, py)?;
    }
    let t = record.column("t").unwrap_or_default();
    let series: Vec<&String> = record
        .names
        .iter()
        .filter(|n| !matches!(n.as_str(), "t" | "r_x" | "r_y"))
        .collect();
    let rows = series.len().div_ceil(2).max(1);
    let panels = right.split_evenly((rows, 2));
    for (i, (panel, name)) in panels.iter().zip(&series).enumerate() {
        let v = record.column(name).unwrap_or_default();
        let set_point = labels
            .set_point(name)
            .and_then(|r| Some((r, record.column(r)?)));
        let series = Series {
            label: labels.label(name),
            v: &v,
            bounds: labels.bounds(name),
            set_point: set_point.as_ref().map(|(r, v)| (*r, v.as_slice())),
            // The time axis is named under the last panel of each column,
            // with the room that takes: every panel has its own ticks.
            time_axis: i + 2 >= series.len(),
        };
        draw_series(panel, &t, &series)?;
    }
    Ok(())
}

/// Every `n`-th point, so that a line has at most [`MAX_POINTS`] vertices;
/// non-finite values are left out.
fn thin(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let every = x.len().div_ceil(MAX_POINTS).max(1);
    x.iter()
        .zip(y)
        .step_by(every)
        .map(|(&a, &b)| (a, b))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect()
}

/// The regulated point's path, its start, its end and the set points.
fn draw_path<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    record: &Record,
    labels: &Labels,
    px: &str,
    py: &str,
) -> DrawResult<DB> {
    let x = record.column(px).unwrap_or_default();
    let y = record.column(py).unwrap_or_default();
    let targets = record.set_points();
    let (x0, x1) = range(x.iter().copied().chain(targets.iter().map(|p| p.0)));
    let (y0, y1) = range(y.iter().copied().chain(targets.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(format!("path of ({px}, {py})"), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(labels.label(px))
        .y_desc(labels.label(py))
        .draw()?;
    let path = thin(&x, &y);
    chart
        .draw_series(LineSeries::new(path.iter().copied(), BLUE.stroke_width(2)))?
        .label("path")
        .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], BLUE.stroke_width(2)));
    if let (Some(&start), Some(&end)) = (path.first(), path.last()) {
        chart
            .draw_series([Circle::new(start, 5, BLACK.filled())])?
            .label("start")
            .legend(|(a, b)| Circle::new((a + 10, b), 4, BLACK.filled()));
        chart
            .draw_series([Circle::new(end, 5, BLUE.filled())])?
            .label("end")
            .legend(|(a, b)| Circle::new((a + 10, b), 4, BLUE.filled()));
    }
    if !targets.is_empty() {
        // A reference that moves every tick is thousands of set points:
        // as many crosses as a line has vertices show it as well.
        let every = targets.len().div_ceil(MAX_POINTS).max(1);
        chart
            .draw_series(
                targets
                    .iter()
                    .step_by(every)
                    .map(|&p| Cross::new(p, 8, RED.stroke_width(3))),
            )?
            .label("set points")
            .legend(|(a, b)| Cross::new((a + 10, b), 5, RED.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// `text` ending at the pixel `at` of `area`'s backend, a few pixels off
/// the line through it: above it in the panel's lower half (below the pixel
/// `middle`), below it in the upper half, so that it stays inside the panel.
fn beside<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    text: String,
    colour: RGBColor,
    middle: i32,
) -> DrawResult<DB> {
    let above = at.1 > middle;
    let pos = Pos::new(HPos::Right, if above { VPos::Bottom } else { VPos::Top });
    let font = ("sans-serif", 13).into_font().color(&colour).pos(pos);
    let (x0, y0) = area.get_base_pixel();
    let y = at.1 - y0 + if above { -4 } else { 4 };
    area.draw(&Text::new(text, (at.0 - x0 - 4, y), font))
}

/// One column's panel: its values, its label, the bounds on it and the
/// set point it is regulated to (the record's column and its values).
struct Series<'a> {
    label: String,
    v: &'a [f64],
    bounds: Vec<&'a Bound>,
    set_point: Option<(&'static str, &'a [f64])>,
    time_axis: bool,
}

/// One column against time.
fn draw_series<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &[f64],
    s: &Series<'_>,
) -> DrawResult<DB> {
    let (t0, t1) = time_range(t.iter().copied());
    let set_values = s.set_point.map_or(&[][..], |(_, r)| r);
    let (v0, v1) = range(
        s.v.iter()
            .chain(set_values)
            .copied()
            .chain(s.bounds.iter().map(|b| b.value)),
    );
    let mut chart = ChartBuilder::on(area)
        .margin(6)
        .x_label_area_size(if s.time_axis { 38 } else { 20 })
        .y_label_area_size(64)
        .build_cartesian_2d(t0..t1, v0..v1)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(5)
        .y_labels(4)
        .label_style(("sans-serif", 12))
        .y_desc(&s.label)
        .axis_desc_style(("sans-serif", 14));
    if s.time_axis {
        mesh.x_desc("t (s)");
    }
    mesh.draw()?;
    chart.draw_series(LineSeries::new(thin(t, s.v), BLUE.stroke_width(1)))?;
    let middle = chart.backend_coord(&(t0, (v0 + v1) / 2.0)).1;
    for b in &s.bounds {
        let line = [(t0, b.value), (t1, b.value)];
        chart.draw_series(DashedLineSeries::new(line, 8, 5, BOUND.stroke_width(2)))?;
        // The key at the line's right end, where a run has mostly settled
        // away from its bounds; the upper bound's below its line, the
        // lower's above: inside the panel either way.
        let text = format!("{} = {}", b.key, b.value);
        beside(
            area,
            chart.backend_coord(&(t1, b.value)),
            text,
            BOUND,
            middle,
        )?;
    }
    if let Some((column, r)) = s.set_point {
        let line = thin(t, r);
        chart.draw_series(DashedLineSeries::new(
            line.iter().copied(),
            6,
            4,
            RED.stroke_width(2),
        ))?;
        // Named at its end, as a bound is, where it was last regulated to.
        if let Some(&end) = line.last() {
            let text = format!("set point ({column})");
            beside(area, chart.backend_coord(&end), text, RED, middle)?;
        }
    }
    Ok(())
}
