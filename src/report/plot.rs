//! `rhcd plot`: one picture of a recorded run, from any CSV rhcd writes
//! rows to (`simulate --out`, `run --record`, `plant --record`). Left, the
//! regulated point's path in the plane with the set points it was sent to;
//! right, every other column against time. PNG or SVG by the file's
//! extension; the text is drawn with a font compiled into the binary, so
//! a machine without fonts draws the same picture.

use super::fonts;
use plotters::coord::Shift;
use plotters::prelude::*;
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
    /// The record is not rows of numbers under a header with `t`.
    #[error("{path}:{line}: {message}")]
    Record {
        /// The record.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The output's extension names no format.
    #[error("{path}: the picture is written as .png or .svg")]
    Format {
        /// The output.
        path: PathBuf,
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

/// A record read back: its column names and rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// The header's names.
    pub names: Vec<String>,
    /// One row per line, one value per name (`NaN` as written).
    pub rows: Vec<Vec<f64>>,
}

impl Record {
    /// Parses CSV text as rhcd writes it: a header, then numbers.
    pub fn parse(text: &str, path: &Path) -> Result<Self, PlotError> {
        let err = |line, message: String| PlotError::Record {
            path: path.to_owned(),
            line,
            message,
        };
        let mut lines = text.lines();
        let header = lines.next().ok_or_else(|| err(1, "empty file".into()))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        if !names.iter().any(|n| n == "t") {
            return Err(err(1, "no column t: not a record rhcd wrote".into()));
        }
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            let row = line
                .split(',')
                .map(|c| {
                    c.trim()
                        .parse::<f64>()
                        .map_err(|_| err(i + 2, format!("{c:?} is not a number")))
                })
                .collect::<Result<Vec<_>, _>>()?;
            if row.len() != names.len() {
                let message = format!("{} cells, the header has {}", row.len(), names.len());
                return Err(err(i + 2, message));
            }
            rows.push(row);
        }
        Ok(Self { names, rows })
    }

    /// The values of column `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(self.rows.iter().map(|r| r[j]).collect())
    }

    /// The columns of the regulated point: the output point (x1, x3) where
    /// the record has it, else the robot's own (x, y).
    pub fn point_columns(&self) -> Option<(&'static str, &'static str)> {
        let has = |n: &str| self.names.iter().any(|m| m == n);
        [("x1", "x3"), ("x", "y")]
            .into_iter()
            .find(|(a, b)| has(a) && has(b))
    }

    /// The set points in the order they were first regulated to (`r_x`,
    /// `r_y`; none when the record has no such columns).
    pub fn set_points(&self) -> Vec<(f64, f64)> {
        let (Some(x), Some(y)) = (self.column("r_x"), self.column("r_y")) else {
            return Vec::new();
        };
        let mut out: Vec<(f64, f64)> = Vec::new();
        for p in x.into_iter().zip(y) {
            if p.0.is_finite() && p.1.is_finite() && !out.contains(&p) {
                out.push(p);
            }
        }
        out
    }
}

/// Picture size, pixels.
const SIZE: (u32, u32) = (1400, 900);
/// Vertices drawn per line: a panel a few hundred pixels wide shows no more.
const MAX_POINTS: usize = 1500;

/// Reads the record at `csv` and writes its picture to `out` (PNG or SVG,
/// by the extension).
pub fn plot_record(csv: &Path, out: &Path) -> Result<(), PlotError> {
    let text = std::fs::read_to_string(csv).map_err(|source| PlotError::Read {
        path: csv.to_owned(),
        source,
    })?;
    let record = Record::parse(&text, csv)?;
    let title = csv
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: out.to_owned(),
        message: e.to_string(),
    };
    fonts();
    match out.extension().and_then(|e| e.to_str()) {
        Some("png") => {
            let root = BitMapBackend::new(out, SIZE).into_drawing_area();
            draw(&root, &record, &title).map_err(|e| draw_err(&e))?;
            root.present().map_err(|e| draw_err(&e))
        }
        Some("svg") => {
            let root = SVGBackend::new(out, SIZE).into_drawing_area();
            draw(&root, &record, &title).map_err(|e| draw_err(&e))?;
            root.present().map_err(|e| draw_err(&e))
        }
        _ => Err(PlotError::Format {
            path: out.to_owned(),
        }),
    }
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// The whole picture on `root`.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    record: &Record,
    title: &str,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 24))?;
    let point = record.point_columns();
    let (left, right) = if point.is_some() {
        root.split_horizontally(SIZE.0 * 2 / 5)
    } else {
        root.split_horizontally(0)
    };
    if let Some((px, py)) = point {
        draw_path(&left, record, px, py)?;
    }
    let t = record.column("t").unwrap_or_default();
    let series: Vec<&String> = record
        .names
        .iter()
        .filter(|n| !matches!(n.as_str(), "t" | "r_x" | "r_y"))
        .collect();
    let rows = series.len().div_ceil(2).max(1);
    for (panel, name) in right.split_evenly((rows, 2)).iter().zip(&series) {
        let v = record.column(name).unwrap_or_default();
        draw_series(panel, &t, &v, name)?;
    }
    Ok(())
}

/// Lower and upper limits of the finite values, padded by 5 %.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (-1.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-6);
    (lo - pad, hi + pad)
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
        .x_desc(format!("{px} [m]"))
        .y_desc(format!("{py} [m]"))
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
        chart
            .draw_series(
                targets
                    .iter()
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

/// One column against time.
fn draw_series<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &[f64],
    v: &[f64],
    name: &str,
) -> DrawResult<DB> {
    let (t0, t1) = range(t.iter().copied());
    let (v0, v1) = range(v.iter().copied());
    let mut chart = ChartBuilder::on(area)
        .margin(6)
        .x_label_area_size(22)
        .y_label_area_size(50)
        .build_cartesian_2d(t0.max(0.0)..t1, v0..v1)?;
    chart
        .configure_mesh()
        .x_labels(5)
        .y_labels(4)
        .label_style(("sans-serif", 12))
        .draw()?;
    chart.draw_series(LineSeries::new(thin(t, v), BLUE.stroke_width(1)))?;
    area.draw(&Text::new(
        name.to_string(),
        (60, 8),
        ("sans-serif", 14).into_font(),
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_reads_back_with_its_point_and_set_points() {
        let text = "t,x1,x2,x3,x4,u1,u2,r_x,r_y\n0,1,0,2,0,NaN,0,0,0\n0.1,0.5,0,1,0,1,1,0,0\n0.2,0.2,0,0.4,0,1,1,2,1\n";
        let r = Record::parse(text, Path::new("r.csv")).unwrap();
        assert_eq!(r.point_columns(), Some(("x1", "x3")));
        assert_eq!(r.set_points(), vec![(0.0, 0.0), (2.0, 1.0)]);
        assert_eq!(r.column("x3").unwrap(), vec![2.0, 1.0, 0.4]);
        assert!(r.column("u1").unwrap()[0].is_nan());
    }

    #[test]
    fn a_bad_record_names_its_line() {
        let e = Record::parse("t,x\n0,1\n0.1,a\n", Path::new("r.csv")).unwrap_err();
        assert_eq!(e.to_string(), "r.csv:3: \"a\" is not a number");
        let e = Record::parse("t,x\n0,1,2\n", Path::new("r.csv")).unwrap_err();
        assert_eq!(e.to_string(), "r.csv:2: 3 cells, the header has 2");
        let e = Record::parse("a,b\n", Path::new("r.csv")).unwrap_err();
        assert!(e.to_string().contains("no column t"), "{e}");
    }
}
