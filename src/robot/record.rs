//! The robot's CSV record of its ticks: t, the state sent, the input
//! applied, the newest input's age and its STOP flag.

use super::RobotError;
use crate::assemble::PlantParts;
use crate::csv::{CsvFile, Open};
use std::path::{Path, PathBuf};

/// The robot's CSV record: where it goes (for the error) and its writer.
pub(super) struct Record {
    path: PathBuf,
    csv: CsvFile,
}

impl Record {
    /// Opened without waiting, as the daemon's record is: the robot keeps its
    /// period, so a slow reader costs rows (the record stops), never ticks.
    pub(super) fn create<const NX: usize, const NU: usize>(
        path: &Path,
        parts: &PlantParts<NX, NU>,
    ) -> Result<Self, RobotError> {
        let mut names = vec!["t"];
        names.extend(parts.state_names);
        names.extend(parts.input_names);
        names.extend(["input_age", "stop"]);
        let csv = CsvFile::create_with_header(path, Open::NoWait, &names)
            .map_err(|source| record_error(path, source))?;
        Ok(Self {
            path: path.to_owned(),
            csv,
        })
    }

    pub(super) fn row(
        &mut self,
        t: f64,
        values: impl Iterator<Item = f64>,
        age: Option<f64>,
        stop: bool,
    ) {
        let tail = [age.unwrap_or(f64::NAN), f64::from(u8::from(stop))];
        self.csv.row(std::iter::once(t).chain(values).chain(tail));
    }

    pub(super) fn finish(self) -> Result<(), RobotError> {
        self.csv
            .finish()
            .map_err(|source| record_error(&self.path, source))
    }
}

fn record_error(path: &Path, source: std::io::Error) -> RobotError {
    RobotError::Record {
        path: path.to_owned(),
        source,
    }
}
