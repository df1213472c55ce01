//! A record read back for its picture: the header's names and the rows of
//! numbers under it, as [`crate::csv`] writes them. Whatever the file is,
//! reading it takes bounded time and memory and work linear in its rows: a
//! FIFO or a device is refused at once, and so is a file past
//! [`MAX_RECORD_BYTES`], a header past [`MAX_COLUMNS`] and a value no axis
//! shows.

use super::axes::AXIS_LIMIT;
use super::plot::PlotError;
use crate::os::BoundedReadError;
use std::collections::HashSet;
use std::path::Path;

/// Largest record read, bytes: about 35 minutes of `run --record` at 1 kHz
/// with the paper's nine columns (some 124 bytes a row), 20 with the
/// unicycle's sixteen; a longer one is plotted in part or thinned
/// (`awk 'NR == 1 || NR % 10 == 1'`). The rows read back take about as much
/// memory again.
pub const MAX_RECORD_BYTES: u64 = 256 << 20;
/// Most columns of a record: a picture has half as many rows of panels.
pub const MAX_COLUMNS: usize = 64;

/// A record read back: its column names and rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// The header's names.
    pub names: Vec<String>,
    /// One row per line, one value per name (`NaN` as written).
    pub rows: Vec<Vec<f64>>,
}

impl Record {
    /// Reads and parses the record at `path`.
    pub fn read(path: &Path) -> Result<Self, PlotError> {
        let bytes = crate::os::read_regular(path, MAX_RECORD_BYTES).map_err(|e| match e {
            BoundedReadError::Io(source) => PlotError::Read {
                path: path.to_owned(),
                source,
            },
            refused => PlotError::Refused {
                path: path.to_owned(),
                reason: refused.to_string(),
            },
        })?;
        let text = String::from_utf8(bytes).map_err(|_| PlotError::Refused {
            path: path.to_owned(),
            reason: "not UTF-8 text: not a record rhcd wrote".into(),
        })?;
        Self::parse(&text, path)
    }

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
        if names.len() > MAX_COLUMNS {
            let message = format!(
                "{} columns; a picture has panels for {MAX_COLUMNS}",
                names.len()
            );
            return Err(err(1, message));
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
            // NaN and the infinities are written for what is not there and
            // are left out of a line; a finite value past the limit is a
            // run that diverged, which no axis can hold with the rest.
            if let Some((name, v)) = names
                .iter()
                .zip(&row)
                .find(|(_, v)| v.abs() > AXIS_LIMIT && v.is_finite())
            {
                let message = format!(
                    "{name} = {v:e} is past ±{AXIS_LIMIT:e}, more than an axis shows (a run that diverged?); \
                     the rows before it can be plotted (head -n {})",
                    i + 1
                );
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
        // Seen ones by their bits (-0 as 0): one look-up a row, so that a
        // reference moving every tick costs linear work, not quadratic.
        let mut seen = HashSet::new();
        let mut out: Vec<(f64, f64)> = Vec::new();
        for p in x.into_iter().zip(y) {
            let key = ((p.0 + 0.0).to_bits(), (p.1 + 0.0).to_bits());
            if p.0.is_finite() && p.1.is_finite() && seen.insert(key) {
                out.push(p);
            }
        }
        out
    }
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
