//! A recorded run: one row per fast-loop tick, the same columns from the
//! simulator (`simulate --out`) and the daemon (`run --record`).

use crate::csv::CsvWriter;
use std::io::{self, Write};

/// The trace's header: `t`, the controller's state and input names, the
/// plant's own states and actuators, then the set point (`r_x`, `r_y`) the
/// fast loop regulated to.
pub fn column_names<'a>(
    state_names: &[&'a str],
    input_names: &[&'a str],
    plant_own: &[&'a str],
) -> Vec<&'a str> {
    std::iter::once("t")
        .chain(state_names.iter().copied())
        .chain(input_names.iter().copied())
        .chain(plant_own.iter().copied())
        .chain(["r_x", "r_y"])
        .collect()
}

/// Where a run's rows go: kept in memory ([`Trace`]), streamed to a CSV
/// ([`CsvWriter`]), or dropped (`()`), so that a run's memory does not grow
/// with its duration unless its rows are wanted in memory.
pub trait RowSink {
    /// The column names, once, before any row.
    fn header(&mut self, names: &[&str]);
    /// One row, one value per column.
    fn push(&mut self, row: &[f64]);
}

impl RowSink for () {
    fn header(&mut self, _: &[&str]) {}
    fn push(&mut self, _: &[f64]) {}
}

/// Rows streamed to a CSV as they come (`simulate --out`); the first write
/// error stops the writing, and [`CsvWriter::finish`] reports it.
impl<W: Write> RowSink for CsvWriter<W> {
    fn header(&mut self, names: &[&str]) {
        CsvWriter::header(self, names);
    }
    fn push(&mut self, row: &[f64]) {
        self.row(row.iter().copied());
    }
}

impl RowSink for Trace {
    fn header(&mut self, names: &[&str]) {
        self.names = names.iter().map(|n| n.to_string()).collect();
        self.data.reserve(self.rows_hint * self.names.len());
    }
    fn push(&mut self, row: &[f64]) {
        Trace::push(self, row);
    }
}

/// Named columns of f64, stored row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    names: Vec<String>,
    data: Vec<f64>,
    rows_hint: usize,
}

impl Trace {
    /// An empty trace with these column names and room for `rows` rows.
    pub fn new(names: Vec<String>, rows: usize) -> Self {
        let data = Vec::with_capacity(rows * names.len());
        Self {
            names,
            data,
            rows_hint: rows,
        }
    }

    /// A trace whose columns a run names (as a [`RowSink`]), with room for
    /// `rows` rows.
    pub fn expecting(rows: usize) -> Self {
        Self::new(Vec::new(), rows)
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
        self.data.len().checked_div(self.width()).unwrap_or(0)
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

    /// Writes the trace as CSV with a header line.
    pub fn write_csv<W: Write>(&self, w: W) -> io::Result<()> {
        let mut csv = CsvWriter::new(w);
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        csv.header(&names);
        for i in 0..self.len() {
            csv.row(self.row(i).iter().copied());
        }
        csv.finish()
    }
}
