//! The configuration file as written: serde structs that refuse unknown keys,
//! with each `kind` a serde enum tagged by that key (so a key that does not
//! apply to the chosen kind is an unknown key) and every default taken from
//! the key's declaration in [`super::keys`].

pub use super::by_name::{RawNamedModel, RawNamedPlant};
pub use super::overrides::Overrides;
pub use super::raw_daemon::{RawLink, RawSafety, RawService};
pub use super::raw_ros2::{CommandType, RawRos2, Reliability, StateType};

use super::keys::{control, disturbance, faults, plant, realtime, report, simulation};
use crate::control::Strategy;
use serde::{Deserialize, Serialize};

/// The whole file.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)] // the fields are the sections of docs/configuration.md's key table
pub struct RawConfig {
    #[serde(default)]
    pub model: RawModel,
    pub plant: RawPlant,
    #[serde(default)]
    pub disturbance: RawDisturbance,
    #[serde(default)]
    pub estimator: super::estimator::RawEstimator,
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
    #[serde(default)]
    pub safety: RawSafety,
    /// `[link]`, None when the file has no such table (then validation
    /// reads the defaults); written out with its defaults either way, so
    /// that a table of defaults is no change.
    #[serde(default, serialize_with = "super::raw_daemon::or_default")]
    pub link: Option<RawLink>,
    /// `[ros2]`, None when the file has no such table.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ros2: Option<RawRos2>,
    #[serde(default)]
    pub service: RawService,
}

/// `[model]`: what the controller plans on, one of the paper's two or a
/// model known by name ([`crate::model::registry`]), whose kind is looked up
/// before its keys are read.
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(untagged)]
pub enum RawModel {
    /// `double_integrator` or `unicycle`.
    Paper(PaperModel),
    /// A model known by name, with its parameters.
    Named(RawNamedModel),
}

impl Default for RawModel {
    fn default() -> Self {
        Self::Paper(PaperModel::DoubleIntegrator {})
    }
}

/// The paper's models. Variants without keys are written `{}` so that serde
/// refuses keys beside their `kind` (a unit variant of a tagged enum
/// ignores them).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PaperModel {
    /// The output point as a double integrator (eq. 20): the paper's controller.
    DoubleIntegrator {},
    /// The unicycle itself.
    Unicycle {},
}

/// `[plant]`: the simulated plant, or a robot on the other end of `[link]`:
/// one of the paper's, or the named model of `[model]`, its kind looked up first.
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(untagged)]
pub enum RawPlant {
    /// `double_integrator`, `unicycle` or `external`.
    Paper(PaperPlant),
    /// A model known by name, with its state and parameters.
    Named(RawNamedPlant),
}

/// The paper's plants and the external one; the unicycle's keys exist only
/// for it.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[allow(missing_docs)] // the fields are the keys of docs/configuration.md's table
pub enum PaperPlant {
    /// Eq. 22.
    DoubleIntegrator {
        initial_state: Vec<f64>,
        #[serde(default = "substeps")]
        substeps: u32,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        state_rate: Option<f64>,
    },
    /// Eqs. 18-19.
    Unicycle {
        initial_state: Vec<f64>,
        #[serde(default = "substeps")]
        substeps: u32,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        state_rate: Option<f64>,
        theta0: f64,
        mass: f64,
        inertia: f64,
        la: f64,
    },
    /// A robot in another process, on the other end of `[link]`. `robot`
    /// (`[plant.robot]`) says what it is: the controller's model takes its
    /// parameters from it, and `rhcd plant` and `simulate` simulate it.
    External {
        robot: Box<RawPlant>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        state_rate: Option<f64>,
    },
    /// A robot that is a ROS 2 participant, reached over `[ros2]`; `robot`
    /// as for `External`.
    Ros2 { robot: Box<RawPlant> },
}

pub(super) fn substeps() -> u32 {
    plant::SUBSTEPS.value()
}

/// `[disturbance]`: which keys exist depends on `kind`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[allow(missing_docs)] // the fields are the keys of docs/configuration.md's table
pub enum RawDisturbance {
    /// No disturbance (`{}`: see [`PaperModel`]).
    None {},
    /// The paper's a·(sin(t x1), sin(t x3)).
    Paper {
        #[serde(default = "paper_amplitude")]
        amplitude: f64,
    },
    /// A constant acceleration.
    Constant { accel: Vec<f64> },
    /// A sinusoid.
    Sine {
        amplitude: f64,
        frequency: f64,
        #[serde(default = "sine_phase")]
        phase: f64,
    },
    /// Random gusts.
    Gust {
        std: f64,
        hold: f64,
        #[serde(default = "gust_seed")]
        seed: u64,
    },
}

impl Default for RawDisturbance {
    fn default() -> Self {
        Self::None {}
    }
}

fn paper_amplitude() -> f64 {
    disturbance::AMPLITUDE.value()
}
fn sine_phase() -> f64 {
    disturbance::PHASE.value()
}
fn gust_seed() -> u64 {
    disturbance::SEED.value()
}

/// `[ocp]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawOcp {
    /// T, seconds.
    pub horizon: f64,
    /// Δ, seconds.
    pub step: f64,
    /// Q: a list (the diagonal) or a list of rows.
    pub q: toml::Value,
    /// R: a list (the diagonal) or a list of rows.
    pub r: toml::Value,
    /// `[ocp.terminal]`.
    pub terminal: RawTerminal,
}

/// `[ocp.terminal]`: how P is chosen.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawTerminal {
    /// Chen & Allgöwer's Lyapunov equation with margin κ.
    ChenAllgower {
        /// κ.
        kappa: f64,
    },
    /// The CARE solution (`{}`: see [`PaperModel`]).
    Care {},
    /// The CARE solution, by the name a named model's file uses for it.
    Lqr {},
    /// P as written (a named model's): a list (the diagonal) or a list of rows.
    Matrix {
        /// P.
        p: toml::Value,
    },
}

/// `[control]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawControl {
    /// The strategy.
    pub strategy: Strategy,
    /// h, seconds.
    pub sampling_period: f64,
    /// The tick period, seconds.
    #[serde(default = "tick")]
    pub tick: f64,
    /// Boundaries without a new plan before the terminal law (0: none).
    #[serde(default = "max_consecutive_misses")]
    pub max_consecutive_misses: u32,
    /// Lower input bounds.
    pub input_min: Option<Vec<f64>>,
    /// Upper input bounds.
    pub input_max: Option<Vec<f64>>,
    /// Lower state bounds.
    pub state_min: Option<Vec<f64>>,
    /// Upper state bounds.
    pub state_max: Option<Vec<f64>>,
    /// The state bounds' L1 weights (soft bounds).
    pub state_weight: Option<Vec<f64>>,
    /// How far inside the state bounds the plans keep.
    pub state_margin: Option<Vec<f64>>,
    /// The L1 weights of the model's path constraints (soft constraints).
    pub constraint_weight: Option<Vec<f64>>,
    /// The L1 weights of the model's terminal constraints.
    pub terminal_constraint_weight: Option<Vec<f64>>,
}

fn tick() -> f64 {
    control::TICK.value()
}
fn max_consecutive_misses() -> u32 {
    control::MAX_CONSECUTIVE_MISSES.value()
}

/// `[simulation]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawSimulation {
    /// Seconds to simulate.
    pub duration: f64,
    /// Extra ticks between a plan's start and its delivery.
    pub plan_delay_ticks: u64,
}

impl Default for RawSimulation {
    fn default() -> Self {
        Self {
            duration: simulation::DURATION.value(),
            plan_delay_ticks: simulation::PLAN_DELAY_TICKS.value(),
        }
    }
}

/// `[reference]`: set points visited in turn.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawReference {
    /// [pₓ, p_y] pairs.
    pub waypoints: Option<Vec<Vec<f64>>>,
    /// Seconds at each.
    pub dwell: Option<f64>,
    /// A CSV file of time-stamped set points.
    pub trajectory: Option<String>,
    /// The trajectory loops.
    #[serde(rename = "loop", default)]
    pub looped: bool,
}

/// `[realtime]`: thread placement and OS real-time features (`run` only).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)] // the fields are the keys of docs/configuration.md's table
pub struct RawRealtime {
    pub pin: bool,
    pub fast_core: usize,
    pub plant_core: usize,
    pub optimizer_core: usize,
    pub fast_priority: i32,
    pub plant_priority: i32,
    pub optimizer_priority: i32,
    pub mlockall: bool,
    pub spin_us: f64,
    pub timer_slack_ns: u64,
}

impl Default for RawRealtime {
    fn default() -> Self {
        Self {
            pin: realtime::PIN.value(),
            fast_core: realtime::FAST_CORE.value(),
            plant_core: realtime::PLANT_CORE.value(),
            optimizer_core: realtime::OPTIMIZER_CORE.value(),
            fast_priority: realtime::FAST_PRIORITY.value(),
            plant_priority: realtime::PLANT_PRIORITY.value(),
            optimizer_priority: realtime::OPTIMIZER_PRIORITY.value(),
            mlockall: realtime::MLOCKALL.value(),
            spin_us: realtime::SPIN_US.value(),
            timer_slack_ns: realtime::TIMER_SLACK_NS.value(),
        }
    }
}

/// `[faults]`: injected faults (`run` only), active for t in [start, stop).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)] // the fields are the keys of docs/configuration.md's table
pub struct RawFaults {
    pub solver_delay_ms: f64,
    pub solver_jitter_ms: f64,
    pub spike_every: u64,
    pub spike_ms: f64,
    pub failure_rate: f64,
    pub nan_rate: f64,
    pub sensor_dropout_rate: f64,
    pub fast_stall_ms: f64,
    pub start: f64,
    pub stop: f64,
    pub seed: u64,
}

impl Default for RawFaults {
    fn default() -> Self {
        Self {
            solver_delay_ms: faults::SOLVER_DELAY_MS.value(),
            solver_jitter_ms: faults::SOLVER_JITTER_MS.value(),
            spike_every: faults::SPIKE_EVERY.value(),
            spike_ms: faults::SPIKE_MS.value(),
            failure_rate: faults::FAILURE_RATE.value(),
            nan_rate: faults::NAN_RATE.value(),
            sensor_dropout_rate: faults::SENSOR_DROPOUT_RATE.value(),
            fast_stall_ms: faults::FAST_STALL_MS.value(),
            start: faults::START.value(),
            stop: faults::STOP.value(),
            seed: faults::SEED.value(),
        }
    }
}

/// `[report]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawReport {
    /// Seconds between periodic summaries.
    pub summary_interval: f64,
    /// Which log events are written: a `tracing` filter (`info`,
    /// `rhcd=debug`, …); `RUST_LOG`, when set, replaces it at start-up.
    pub log_level: String,
}

impl Default for RawReport {
    fn default() -> Self {
        Self {
            summary_interval: report::SUMMARY_INTERVAL.value(),
            log_level: report::LOG_LEVEL.value().into(),
        }
    }
}
