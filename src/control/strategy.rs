//! The four strategies compared in the paper's example, on one code path.

use crate::ne::correction::Correction;
use std::fmt;
use std::str::FromStr;

/// How the controller deals with computation time.
/// The same names in configs (serde) and on the command line (clap).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize, clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// Zero computation time: solve at the measured x(t_k) and apply at once
    /// (simulation only).
    Ideal,
    /// Prediction only (Milam et al., reference 5 of the paper).
    Unmodified,
    /// Algorithm 1: prediction, then the NE correction from δx₀.
    Modified,
    /// Prediction, then NE feedback at every fast-loop tick.
    Feedback,
}

impl Strategy {
    /// All strategies, in the order the reports list them.
    pub const ALL: [Strategy; 4] = [
        Strategy::Ideal,
        Strategy::Unmodified,
        Strategy::Modified,
        Strategy::Feedback,
    ];

    /// The name used in configs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Ideal => "ideal",
            Strategy::Unmodified => "unmodified",
            Strategy::Modified => "modified",
            Strategy::Feedback => "feedback",
        }
    }

    /// The fast loop's correction for this strategy.
    pub fn correction(self) -> Correction {
        match self {
            Strategy::Ideal | Strategy::Unmodified => Correction::None,
            Strategy::Modified => Correction::Propagated,
            Strategy::Feedback => Correction::Feedback,
        }
    }

    /// True when the optimizer solves from a prediction one period ahead.
    pub fn predicts(self) -> bool {
        self != Strategy::Ideal
    }
}

impl fmt::Display for Strategy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The name is not one of the strategies.
#[derive(Debug, thiserror::Error)]
#[error("unknown strategy (expected ideal, unmodified, modified or feedback)")]
pub struct UnknownStrategy;

impl FromStr for Strategy {
    type Err = UnknownStrategy;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Strategy::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or(UnknownStrategy)
    }
}
