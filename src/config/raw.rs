//! The configuration file as written: serde structs that refuse unknown keys.

use super::ConfigError;
use serde::Deserialize;

/// The whole file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawConfig {
    #[serde(default)]
    pub model: RawModel,
    pub plant: RawPlant,
    #[serde(default)]
    pub disturbance: RawDisturbance,
    pub ocp: RawOcp,
    pub control: RawControl,
    #[serde(default)]
    pub simulation: RawSimulation,
    #[serde(default)]
    pub reference: RawReference,
    #[serde(default)]
    pub realtime: RawRealtime,
    #[serde(default)]
    pub faults: RawFaults,
    #[serde(default)]
    pub report: RawReport,
}

/// `[reference]`: set points visited in turn.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawReference {
    pub waypoints: Option<Vec<Vec<f64>>>,
    pub dwell: Option<f64>,
}

/// `[realtime]`: thread placement and OS real-time features (`run` only).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawRealtime {
    pub pin: Option<bool>,
    pub fast_core: Option<usize>,
    pub plant_core: Option<usize>,
    pub optimizer_core: Option<usize>,
    pub fast_priority: Option<i32>,
    pub plant_priority: Option<i32>,
    pub optimizer_priority: Option<i32>,
    pub mlockall: Option<bool>,
    pub spin_us: Option<f64>,
    pub timer_slack_ns: Option<u64>,
}

/// `[faults]`: injected faults (`run` only), active for t in [start, stop).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawFaults {
    pub solver_delay_ms: Option<f64>,
    pub solver_jitter_ms: Option<f64>,
    pub spike_every: Option<u64>,
    pub spike_ms: Option<f64>,
    pub failure_rate: Option<f64>,
    pub nan_rate: Option<f64>,
    pub sensor_dropout_rate: Option<f64>,
    pub start: Option<f64>,
    pub stop: Option<f64>,
    pub seed: Option<u64>,
}

/// `[report]`.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawReport {
    pub summary_interval: Option<f64>,
}

/// `[model]`: what the controller plans on.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawModel {
    pub kind: Option<String>,
}

/// `[plant]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawPlant {
    pub kind: String,
    pub initial_state: Vec<f64>,
    pub substeps: Option<u32>,
    pub theta0: Option<f64>,
    pub mass: Option<f64>,
    pub inertia: Option<f64>,
    pub la: Option<f64>,
}

/// `[disturbance]`; which keys apply depends on `kind`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawDisturbance {
    pub kind: String,
    pub amplitude: Option<f64>,
    pub accel: Option<Vec<f64>>,
    pub frequency: Option<f64>,
    pub phase: Option<f64>,
    pub std: Option<f64>,
    pub hold: Option<f64>,
    pub seed: Option<u64>,
}

impl Default for RawDisturbance {
    fn default() -> Self {
        Self {
            kind: "none".into(),
            amplitude: None,
            accel: None,
            frequency: None,
            phase: None,
            std: None,
            hold: None,
            seed: None,
        }
    }
}

/// `[ocp]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawOcp {
    pub horizon: f64,
    pub step: f64,
    /// A list (the diagonal) or a list of rows.
    pub q: toml::Value,
    /// A list (the diagonal) or a list of rows.
    pub r: toml::Value,
    pub terminal: RawTerminal,
}

/// `[ocp.terminal]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawTerminal {
    pub kind: String,
    pub kappa: Option<f64>,
}

/// `[control]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawControl {
    pub strategy: String,
    pub sampling_period: f64,
    pub tick: Option<f64>,
    pub max_consecutive_misses: Option<u32>,
    pub input_min: Option<Vec<f64>>,
    pub input_max: Option<Vec<f64>>,
}

/// `[simulation]`.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RawSimulation {
    pub duration: Option<f64>,
    pub plan_delay_ticks: Option<u64>,
}

/// Values from the command line that replace the file's before validation, so
/// that they are checked (and named in errors) like the file's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `control.strategy`.
    pub strategy: Option<String>,
    /// `simulation.duration`.
    pub duration: Option<f64>,
}

impl Overrides {
    /// Writes the overrides into `raw`.
    pub fn apply(&self, raw: &mut RawConfig) {
        if let Some(s) = &self.strategy {
            raw.control.strategy = s.clone();
        }
        if let Some(d) = self.duration {
            raw.simulation.duration = Some(d);
        }
    }
}

/// 1-based line and column of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

/// Parses TOML into the raw structs, with errors on one line that name the
/// file position and the key path.
pub fn parse(text: &str, origin: &str) -> Result<RawConfig, ConfigError> {
    let located = |e: &toml::de::Error| match e.span() {
        Some(span) => {
            let (l, c) = line_col(text, span.start);
            format!("{origin}:{l}:{c}")
        }
        None => origin.to_string(),
    };
    let one_line = |m: &str| m.trim().replace('\n', " ");
    let de = toml::Deserializer::parse(text).map_err(|e| ConfigError::Parse {
        location: located(&e),
        message: one_line(e.message()),
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let key = if path == "." {
            String::new()
        } else {
            format!(": {path}")
        };
        ConfigError::Parse {
            location: format!("{}{key}", located(&inner)),
            message: one_line(inner.message()),
        }
    })
}
