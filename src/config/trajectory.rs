//! `reference.trajectory`: the CSV file of time-stamped set points, read
//! once at load into the fixed table the plans carry.
//!
//! The header names the columns: `t` and each of the model's set-point
//! coordinates (`p_x, p_y`, or a named model's own), in any order, each
//! once; a column of any other name is refused, since a misspelt one would
//! otherwise be a coordinate silently held at 0. Each error names the file,
//! its line and, where it is one cell's fault, its column.

use super::ConfigError;
use crate::control::{MAX_TRAJECTORY_ROWS, Reference, Trajectory, TrajectoryError};
use std::path::Path;

/// Largest trajectory file read: [`MAX_TRAJECTORY_ROWS`] rows of three
/// numbers spelt out in full (some 25 characters each) fit well inside it.
pub const MAX_TRAJECTORY_BYTES: u64 = 256 * 1024;

/// Where a trajectory's file is found.
pub(super) enum Files<'a> {
    /// On disk, a relative path from this directory.
    Dir(&'a Path),
    /// A shipped config's companion files, compiled in beside it, by name;
    /// any other path on disk, a relative one from the working directory.
    Shipped(&'a [(&'static str, &'static str)]),
}

/// `cfg` with `raw`'s trajectory, if it names one, as its reference, each
/// row inside the safety envelope.
pub(super) fn attach(
    cfg: &mut super::Config,
    raw: &super::raw::RawReference,
    files: Files,
) -> Result<(), ConfigError> {
    let Some(path) = &raw.trajectory else {
        return Ok(());
    };
    let names = cfg.setpoint_names();
    let reference = match files {
        Files::Shipped(list) => match list.iter().find(|(n, _)| n == path) {
            Some((name, text)) => from_text(text, &format!("embedded {name}"), &names, raw.looped)?,
            None => load(path, Path::new(""), &names, raw.looped)?,
        },
        Files::Dir(dir) => load(path, dir, &names, raw.looped)?,
    };
    let rows = reference.trajectory().map_or(&[][..], |t| t.rows());
    for r in rows {
        if !cfg.safety.holds_setpoint(r[1].hypot(r[2])) {
            return Err(ConfigError::Invalid {
                key: "reference.trajectory".into(),
                value: format!("{path:?}"),
                reason: format!(
                    "its set point at t = {} ({}, {}) is {}",
                    r[0],
                    r[1],
                    r[2],
                    cfg.safety.outside_margin()
                ),
            });
        }
    }
    cfg.reference = reference;
    Ok(())
}

/// The reference following the trajectory in `path` (relative: to `dir`),
/// in the set-point coordinates `names`, looped if `looped`.
pub fn load(
    path: &str,
    dir: &Path,
    names: &[&'static str],
    looped: bool,
) -> Result<Reference, ConfigError> {
    let file = dir.join(path);
    let shown = file.display().to_string();
    // Every refusal of the file itself names the key and the path as written
    // beside the path it was looked for at (relative to the config's file).
    let bytes = crate::os::read_regular(&file, MAX_TRAJECTORY_BYTES).map_err(|e| {
        let why = match e {
            crate::os::BoundedReadError::Io(source) => format!("cannot read it: {source}"),
            other => other.to_string(),
        };
        ConfigError::Invalid {
            key: "reference.trajectory".into(),
            value: format!("{path:?}"),
            reason: format!("{shown}: {why}"),
        }
    })?;
    let text = String::from_utf8(bytes).map_err(|_| at(&shown, 1, None, "not UTF-8 text"))?;
    from_text(&text, &shown, names, looped)
}

/// The reference following the trajectory of CSV `text`, its messages
/// naming it `shown`.
fn from_text(
    text: &str,
    shown: &str,
    names: &[&'static str],
    looped: bool,
) -> Result<Reference, ConfigError> {
    let (rows, lines) =
        parse(text, names).map_err(|(line, column, why)| at(shown, line, column, &why))?;
    let trajectory = Trajectory::new(&rows, looped).map_err(|e| {
        let (line, column) = match e {
            TrajectoryError::Empty => (lines.header + 1, None),
            TrajectoryError::TooManyRows(_) => (*lines.rows.last().unwrap_or(&lines.header), None),
            TrajectoryError::NotFinite { row, column, .. } => (lines.rows[row], Some(column)),
            TrajectoryError::NotIncreasing { row, .. } => (lines.rows[row], Some(0)),
        };
        let column = column.map(|c| if c == 0 { "t" } else { names[c - 1] });
        let why = match e {
            TrajectoryError::Empty => "no rows after the header: a trajectory needs one".into(),
            TrajectoryError::NotIncreasing { t, previous, .. } => {
                format!("t = {t} is not after the row before's t = {previous}")
            }
            other => other.to_string(),
        };
        at(shown, line, column, &why)
    })?;
    Ok(Reference::following(trajectory))
}

/// `file:line[:column]` and the reason, as a parse error.
fn at(file: &str, line: usize, column: Option<&str>, why: &str) -> ConfigError {
    let location = match column {
        Some(c) => format!("{file}:{line}: column {c}"),
        None => format!("{file}:{line}"),
    };
    ConfigError::Parse {
        location,
        message: format!("reference.trajectory: {why}"),
    }
}

/// Where the header and each row are in the file (1-based lines).
struct Lines {
    header: usize,
    rows: Vec<usize>,
}

/// What is wrong where: (line, column, why).
type Fault = (usize, Option<&'static str>, String);

/// The rows (t, a, b) of `text`, b = 0 for a model with one coordinate,
/// with their lines. Blank lines are skipped; the first other is the header.
fn parse(text: &str, names: &[&'static str]) -> Result<(Vec<[f64; 3]>, Lines), Fault> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    let (header_line, header) = lines.by_ref().find(|(_, l)| !l.is_empty()).ok_or((
        1,
        None,
        "empty file: expected a header such as `t,p_x,p_y`".to_string(),
    ))?;
    let cells: Vec<&str> = header.split(',').map(str::trim).collect();
    // Which slot each column fills: 0 is t, 1 + i the i-th coordinate.
    let mut slot = Vec::with_capacity(cells.len());
    for c in &cells {
        let s = std::iter::once("t")
            .chain(names.iter().copied())
            .position(|n| n == *c)
            .ok_or_else(|| {
                (
                    header_line,
                    None,
                    format!("unknown column {c:?}: expected t and {}", names.join(", ")),
                )
            })?;
        if slot.contains(&s) {
            return Err((header_line, None, format!("column {c:?} twice")));
        }
        slot.push(s);
    }
    for (s, n) in std::iter::once("t")
        .chain(names.iter().copied())
        .enumerate()
    {
        if !slot.contains(&s) {
            return Err((header_line, None, format!("missing column {n:?}")));
        }
    }
    let mut rows = Vec::new();
    let mut at_line = Vec::new();
    for (line, l) in lines {
        if l.is_empty() {
            continue;
        }
        if rows.len() == MAX_TRAJECTORY_ROWS {
            return Err((line, None, format!("more than {MAX_TRAJECTORY_ROWS} rows")));
        }
        let values: Vec<&str> = l.split(',').map(str::trim).collect();
        if values.len() != slot.len() {
            return Err((
                line,
                None,
                format!("{} cells; the header has {}", values.len(), slot.len()),
            ));
        }
        let mut row = [0.0; 3];
        for (v, &s) in values.iter().zip(&slot) {
            let name = if s == 0 { "t" } else { names[s - 1] };
            let x: f64 = v
                .parse()
                .map_err(|_| (line, Some(name), format!("{v:?} is not a number")))?;
            if !x.is_finite() {
                return Err((line, Some(name), format!("{v} is not a finite number")));
            }
            row[s] = x;
        }
        rows.push(row);
        at_line.push(line);
    }
    Ok((
        rows,
        Lines {
            header: header_line,
            rows: at_line,
        },
    ))
}
