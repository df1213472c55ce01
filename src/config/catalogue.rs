//! Every key in the order of docs/configuration.md's key table, and the
//! `kind` keys. A `kind` key's accepted names and default kind are asked of
//! its raw serde enum, and the raw structs take their defaults from
//! [`super::keys`]; so the `kind` keys, and the list that holds them with the
//! others, sit here, above both.

use super::estimator::RawEstimator;
use super::keys::{
    Absent::*, Declared, Key, Range::*, control, default_cell, disturbance, estimator, faults,
    link, ocp, plant, realtime, reference, report, ros2, safety, service, simulation,
};
use super::kinds;
use super::raw::{RawDisturbance, RawModel, RawPlant, RawTerminal};
use crate::model::registry;
use std::sync::OnceLock;

/// `model.kind`.
pub const MODEL_KIND: Key<&str> = Key {
    name: "model.kind",
    default: Kind(kinds::default_name::<RawModel>),
    range: OneOf(model_kinds),
    doc: "what the controller plans on: the output point as a double integrator (eq. 20), the unicycle itself (needs a unicycle plant), or a model known by name (built in, or registered by the program rhcd runs in), whose parameters are the other keys of `[model]`, each defaulting to the model's own",
};
/// `plant.kind`.
pub const PLANT_KIND: Key<&str> = Key {
    name: "plant.kind",
    default: Required,
    range: OneOf(plant_kinds),
    doc: "the double integrator (eq. 22), the unicycle (eqs. 18-19; driven through eq. 21 at every tick, or directly by F and τ when the model is the unicycle), a robot in another process over `[link]`, a robot on ROS 2 over `[ros2]` (docs/ros2.md), or the model known by name of `model.kind`, whose keys are `initial_state`, `substeps` and the model's parameters (each defaulting to `[model]`'s)",
};
/// `disturbance.kind`.
pub const DISTURBANCE_KIND: Key<&str> = Key {
    name: "disturbance.kind",
    default: Kind(kinds::default_name::<RawDisturbance>),
    range: OneOf(kinds::names::<RawDisturbance>),
    doc: "acceleration g on the output point: none, the paper's (a·sin(t x1), a·sin(t x3)), constant, a sinusoid or random gusts (the paper's vanishes only at the origin: a set point elsewhere is held with an offset, 0.71 m after 20 s of config/unicycle.toml with its waypoint at (3, 1))",
};
/// `estimator.kind`.
pub const ESTIMATOR_KIND: Key<&str> = Key {
    name: "estimator.kind",
    default: Kind(kinds::default_name::<RawEstimator>),
    range: OneOf(kinds::names::<RawEstimator>),
    doc: "what the fast loop estimates beyond its samples: nothing (each sample is the state, and only the model moves it), or a constant push d on the derivatives of the states the model declares disturbed, learnt from each sample's difference from its prediction; the predictions and the plans then cancel it, so that a set point is held without an offset (docs/design.md, offset-free control)",
};
/// `ocp.terminal.kind`.
pub const TERMINAL_KIND: Key<&str> = Key {
    name: "ocp.terminal.kind",
    default: Required,
    range: OneOf(kinds::names::<RawTerminal>),
    doc: "how P is chosen: the Lyapunov equation with margin κ, the CARE solution (`care`, also written `lqr`), or P as written (`matrix`, for a model known by name; one that brings its own terminal law needs it)",
};

/// The paper's kinds of `key`'s enum `T`, then the models built in by name
/// (those a program registers are not known when the key table is written).
fn with_builtin<T: serde::de::DeserializeOwned>(
    cell: &'static OnceLock<Vec<&'static str>>,
) -> &'static [&'static str] {
    cell.get_or_init(|| {
        let named = registry::builtin().into_iter().map(|m| m.kind());
        kinds::names::<T>().iter().copied().chain(named).collect()
    })
}

fn model_kinds() -> &'static [&'static str] {
    static CELL: OnceLock<Vec<&'static str>> = OnceLock::new();
    with_builtin::<RawModel>(&CELL)
}

fn plant_kinds() -> &'static [&'static str] {
    static CELL: OnceLock<Vec<&'static str>> = OnceLock::new();
    with_builtin::<RawPlant>(&CELL)
}

/// In the key table's order.
const KEYS: &[&dyn Declared] = &[
    &MODEL_KIND,
    &PLANT_KIND,
    &plant::ROBOT,
    &plant::INITIAL_STATE,
    &plant::SUBSTEPS,
    &plant::STATE_RATE,
    &plant::MASS,
    &plant::INERTIA,
    &plant::LA,
    &plant::THETA0,
    &DISTURBANCE_KIND,
    &disturbance::AMPLITUDE,
    &disturbance::ACCEL,
    &disturbance::FREQUENCY,
    &disturbance::PHASE,
    &disturbance::STD,
    &disturbance::HOLD,
    &disturbance::SEED,
    &ESTIMATOR_KIND,
    &estimator::TIME_CONSTANT,
    &ocp::HORIZON,
    &ocp::STEP,
    &ocp::Q,
    &ocp::R,
    &TERMINAL_KIND,
    &ocp::KAPPA,
    &ocp::P,
    &control::STRATEGY,
    &control::SAMPLING_PERIOD,
    &control::TICK,
    &control::INPUT_MIN,
    &control::INPUT_MAX,
    &control::STATE_MIN,
    &control::STATE_MAX,
    &control::STATE_WEIGHT,
    &control::STATE_MARGIN,
    &control::CONSTRAINT_WEIGHT,
    &control::TERMINAL_CONSTRAINT_WEIGHT,
    &control::MAX_CONSECUTIVE_MISSES,
    &simulation::DURATION,
    &simulation::PLAN_DELAY_TICKS,
    &reference::WAYPOINTS,
    &reference::DWELL,
    &reference::TRAJECTORY,
    &reference::LOOP,
    &realtime::PIN,
    &realtime::FAST_CORE,
    &realtime::PLANT_CORE,
    &realtime::OPTIMIZER_CORE,
    &realtime::FAST_PRIORITY,
    &realtime::PLANT_PRIORITY,
    &realtime::OPTIMIZER_PRIORITY,
    &realtime::MLOCKALL,
    &realtime::SPIN_US,
    &realtime::TIMER_SLACK_NS,
    &faults::SOLVER_DELAY_MS,
    &faults::SOLVER_JITTER_MS,
    &faults::SPIKE_EVERY,
    &faults::SPIKE_MS,
    &faults::FAILURE_RATE,
    &faults::NAN_RATE,
    &faults::SENSOR_DROPOUT_RATE,
    &faults::FAST_STALL_MS,
    &faults::START,
    &faults::STOP,
    &faults::SEED,
    &report::SUMMARY_INTERVAL,
    &report::LOG_LEVEL,
    &safety::MAX_SAMPLE_AGE,
    &safety::HOLD,
    &safety::RECOVERY,
    &safety::MAX_STATE,
    &link::LISTEN,
    &link::ALLOW,
    &link::TIMEOUT,
    &link::KEY_FILE,
    &ros2::DOMAIN_ID,
    &ros2::NAMESPACE,
    &ros2::NODE_NAME,
    &ros2::STATE_TOPIC,
    &ros2::STATE_RATE,
    &ros2::STATE_TYPE,
    &ros2::STATE_JOINTS,
    &ros2::STATE_RELIABILITY,
    &ros2::STATE_DEPTH,
    &ros2::COMMAND_TOPIC,
    &ros2::COMMAND_TYPE,
    &ros2::COMMAND_RELIABILITY,
    &ros2::COMMAND_DEPTH,
    &ros2::GOAL_TOPIC,
    &ros2::DIAGNOSTICS_TOPIC,
    &ros2::FRAME_ID,
    &ros2::CHILD_FRAME_ID,
    &service::CONTROL_SOCKET,
];

/// Every key, in the key table's order.
pub fn all() -> impl Iterator<Item = &'static dyn Declared> {
    KEYS.iter().copied()
}

/// The key named `name`, if declared.
pub fn find(name: &str) -> Option<&'static dyn Declared> {
    all().find(|k| k.name() == name)
}

/// The key table of docs/configuration.md: its header and one row per key.
pub fn key_table() -> String {
    let mut out = String::from("| key | meaning | default |\n|---|---|---|\n");
    for k in all() {
        let meaning = match k.range().describe() {
            Some(range) => format!("{}; {range}", k.doc()),
            None => k.doc().to_string(),
        };
        out.push_str(&format!(
            "| `{}` | {meaning} | {} |\n",
            k.name(),
            default_cell(&k.fill())
        ));
    }
    out
}
