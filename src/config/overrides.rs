//! Values from the command line that replace the file's before validation.

use super::ConfigError;
use super::raw::RawConfig;
use crate::control::Strategy;

/// Values from the command line that replace the file's before validation, so
/// that they are checked (and named in errors) like the file's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `control.strategy`.
    pub strategy: Option<Strategy>,
    /// `simulation.duration`.
    pub duration: Option<f64>,
}

impl Overrides {
    /// Writes the overrides into `raw` (a strategy is one by its type: the
    /// command line refuses a name that is not).
    pub fn apply(&self, raw: &mut RawConfig) -> Result<(), ConfigError> {
        if let Some(s) = self.strategy {
            raw.control.strategy = s;
        }
        if let Some(d) = self.duration {
            raw.simulation.duration = d;
        }
        Ok(())
    }
}
