//! `[estimator]`: what the fast loop estimates beyond its samples, as
//! written and as validated.

use super::ConfigError;
use super::keys::estimator as keys;
use serde::{Deserialize, Serialize};

/// `[estimator]` as written: which keys exist depends on `kind`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[allow(missing_docs)] // the fields are the keys of docs/configuration.md's table
pub enum RawEstimator {
    /// Every sample is the exact state, nothing unmodelled pushes.
    None {},
    /// A constant push on the model's disturbed states' derivatives.
    Disturbance {
        #[serde(default = "time_constant")]
        time_constant: f64,
    },
}

impl Default for RawEstimator {
    fn default() -> Self {
        Self::None {}
    }
}

fn time_constant() -> f64 {
    keys::TIME_CONSTANT.value()
}

/// The validated `[estimator]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EstimatorSpec {
    /// No estimator.
    None,
    /// The disturbance observer, its estimate's error decaying as
    /// e^{−t/τ}.
    Disturbance {
        /// τ in seconds.
        time_constant: f64,
    },
}

/// Validates `[estimator]`.
pub(super) fn estimator(raw: &RawEstimator) -> Result<EstimatorSpec, ConfigError> {
    Ok(match raw {
        RawEstimator::None {} => EstimatorSpec::None,
        RawEstimator::Disturbance { time_constant } => EstimatorSpec::Disturbance {
            time_constant: keys::TIME_CONSTANT.check(*time_constant)?,
        },
    })
}
