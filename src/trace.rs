//! A recorded run: one row per fast-loop tick, the same columns from the
//! simulator (`simulate --out`) and the daemon (`run --record`).

use std::io::{self, Write};

/// The trace's header: `t`, the controller's state and input names, then the
/// plant's own states and actuators.
pub fn column_names<'a>(
    state_names: &[&'a str],
    input_names: &[&'a str],
    plant_own: &[&'a str],
) -> Vec<&'a str> {
    std::iter::once("t")
        .chain(state_names.iter().copied())
        .chain(input_names.iter().copied())
        .chain(plant_own.iter().copied())
        .collect()
}

/// Named columns of f64, stored row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    names: Vec<String>,
    data: Vec<f64>,
}

impl Trace {
    /// An empty trace with these column names and room for `rows` rows.
    pub fn new(names: Vec<String>, rows: usize) -> Self {
        let data = Vec::with_capacity(rows * names.len());
        Self { names, data }
    }

    /// The column names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The number of columns.
    pub fn width(&self) -> usize {
        self.names.len()
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.data.len() / self.width()
    }

    /// True when no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Appends a row; it must have one value per column.
    pub fn push(&mut self, row: &[f64]) {
        assert_eq!(row.len(), self.width(), "row width");
        self.data.extend_from_slice(row);
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.width()..(i + 1) * self.width()]
    }

    /// The values of the column called `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(
            self.data
                .iter()
                .skip(j)
                .step_by(self.width())
                .copied()
                .collect(),
        )
    }

    /// max |`column`| over the last `seconds` of the trace, if it has that column.
    pub fn tail_max(&self, column: &str, seconds: f64) -> Option<f64> {
        let (t, v) = (self.column("t")?, self.column(column)?);
        Some(crate::score::tail_max(&t, &v, seconds))
    }

    /// Writes the trace as CSV with a header line.
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        writeln!(w, "{}", self.names.join(","))?;
        for i in 0..self.len() {
            let mut first = true;
            for v in self.row(i) {
                if !first {
                    w.write_all(b",")?;
                }
                first = false;
                write!(w, "{v}")?;
            }
            w.write_all(b"\n")?;
        }
        w.flush()
    }
}
