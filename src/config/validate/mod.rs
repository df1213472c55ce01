//! Raw config → typed [`Config`], refusing every out-of-range or
//! inconsistent value: each value is accepted as written or refused with one
//! line naming its key; nothing is coerced. Which keys exist for which `kind`
//! is already settled by the raw structs.
//!
//! This file is the order in which the sections are validated (a section
//! that needs another's value, such as the tick, comes after it); the
//! sections are in [`system`] (the paper's plants, the disturbance, the
//! paper's weights), [`named`] (a model known by name: its parameters, its
//! plant, its weights and bounds), [`control`] (the grid, the bounds, the set
//! points), [`runtime`] (what only the daemon uses) and [`ros2`] (a robot
//! on ROS 2), and the checks they are made of in [`check`] and [`matrix`].

pub(super) mod check;
mod constraints;
mod control;
mod matrix;
mod named;
mod rate;
pub(super) mod ros2;
mod ros2_names;
mod runtime;
mod system;

pub use check::echo;

use super::raw::{PaperModel, RawConfig, RawModel, RawPlant};
use super::*;
use crate::config::{keys, limits};
use crate::control::Envelope;
use crate::model::ModelSpec;
use check::{invalid, seconds, within};
use control::{grid, reference};
use runtime::{control_socket, faults, link, log_level, realtime, safety};
use system::{disturbance, ocp};

/// The paper's set-point coordinates.
const POINT: [&str; 2] = ["p_x", "p_y"];

/// The model, the plant and what their kind decides: the initial state as
/// the safety envelope sees it and the set point's coordinates.
struct Problem {
    model: ModelKind,
    plant: PlantSpec,
    initial_state: Vec<f64>,
    /// The units of `initial_state`'s components (an angle's is "rad").
    initial_units: Vec<&'static str>,
    /// The controller's states the envelope covers.
    envelope: Envelope,
    setpoint: Vec<&'static str>,
    /// The names of the controller's inputs and states, which its
    /// constraints are written in, and of the constraints it declares.
    inputs: Vec<&'static str>,
    states: Vec<&'static str>,
    path: Vec<&'static str>,
    terminal: Vec<&'static str>,
}

/// The names of a model's inputs or states.
fn names(vars: &[crate::model::Var]) -> Vec<&'static str> {
    vars.iter().map(|v| v.name).collect()
}

/// The units of a model's states.
fn units(states: &[crate::model::Var]) -> Vec<&'static str> {
    states.iter().map(|v| v.unit).collect()
}

/// The paper's weights of a named model's config, which has its own (in
/// its [`NamedSpec`]) and never reads these.
fn unused_ocp() -> OcpSpec {
    OcpSpec {
        q: nalgebra::SMatrix::zeros(),
        r: nalgebra::SMatrix::zeros(),
        terminal: TerminalKind::Care,
    }
}

/// A kind as the file writes it, quoted.
fn written_kind(p: &impl serde::Serialize) -> String {
    toml::Value::try_from(p)
        .ok()
        .and_then(|v| Some(format!("{:?}", v.get("kind")?.as_str()?)))
        .unwrap_or_default()
}

/// `[model]` and `[plant]`: the paper's two models with their plants, or a
/// model known by name whose plant is the same model.
fn problem(raw: &RawConfig) -> Result<Problem, ConfigError> {
    let (table, robot, external) = system::robot(&raw.plant)?;
    let kind_key = format!("{table}.kind");
    match (&raw.model, robot) {
        (RawModel::Named(m), RawPlant::Named(p)) if m.info.kind() == p.info.kind() => {
            let model = named::model(m)?;
            let (params, x0, plant) = named::plant(table, p, &model, external)?;
            let named = named::problem(m.info, &model, &raw.ocp)?;
            Ok(Problem {
                model: ModelKind::Named(Box::new(named::spec(
                    m.info,
                    model,
                    params,
                    x0.clone(),
                    named,
                ))),
                plant,
                initial_state: x0,
                initial_units: units(&m.info.states()),
                envelope: Envelope::of_units(units(&m.info.states())),
                setpoint: names(m.info.setpoint()),
                inputs: names(&m.info.inputs()),
                states: names(&m.info.states()),
                path: names(m.info.constraints().0),
                terminal: names(m.info.constraints().1),
            })
        }
        (RawModel::Named(m), other) => Err(invalid(
            &kind_key,
            written_kind(other),
            format!(
                "model.kind = {:?} needs {kind_key} = {:?}: the true robot is the same model (its parameters may differ)",
                m.info.kind(),
                m.info.kind()
            ),
        )),
        (RawModel::Paper(_), RawPlant::Named(p)) => Err(invalid(
            &kind_key,
            format!("{:?}", p.info.kind()),
            format!(
                "a plant known by name needs model.kind = {:?} (the controller's model of it)",
                p.info.kind()
            ),
        )),
        (RawModel::Paper(m), RawPlant::Paper(p)) => {
            let plant = system::plant(table, p, external)?;
            let (model, states, inputs) = match m {
                PaperModel::DoubleIntegrator {} => (
                    ModelKind::DoubleIntegrator,
                    <crate::model::DoubleIntegrator as ModelSpec<4, 2, 4>>::STATES.to_vec(),
                    <crate::model::DoubleIntegrator as ModelSpec<4, 2, 4>>::INPUTS.to_vec(),
                ),
                PaperModel::Unicycle {} => {
                    if !matches!(plant.kind, PlantKind::Unicycle { .. }) {
                        return Err(invalid(
                            "model.kind",
                            "\"unicycle\"",
                            "needs plant.kind = \"unicycle\" (or an external plant whose plant.robot is one: its mass, inertia and la)",
                        ));
                    }
                    (
                        ModelKind::Unicycle,
                        <crate::model::Unicycle as ModelSpec<5, 2, 4>>::STATES.to_vec(),
                        <crate::model::Unicycle as ModelSpec<5, 2, 4>>::INPUTS.to_vec(),
                    )
                }
            };
            // The initial state is the regulated point's (x1..x4), whatever
            // the model: positions and speeds, all covered.
            let point = <crate::model::DoubleIntegrator as ModelSpec<4, 2, 4>>::STATES;
            Ok(Problem {
                model,
                plant,
                initial_state: plant.initial_state.as_slice().to_vec(),
                initial_units: units(&point),
                envelope: Envelope::of_units(units(&states)),
                setpoint: POINT.to_vec(),
                inputs: names(&inputs),
                states: names(&states),
                // The paper's controllers declare none.
                path: Vec::new(),
                terminal: Vec::new(),
            })
        }
    }
}

/// Validates a whole raw config.
pub fn validate(raw: &RawConfig) -> Result<Config, ConfigError> {
    let mut problem = problem(raw)?;
    let grid = grid(&raw.ocp, &raw.control)?;
    problem.plant.state_rate = rate::declared(raw)?;
    let rate = problem.plant.state_rate;
    let ages = (
        rate::max_sample_age(raw, rate, grid.tick_period)?,
        rate::stale_ticks(rate, grid.tick_period),
    );
    let s = &raw.simulation;
    let duration = keys::simulation::DURATION.check(s.duration)?;
    let duration_ticks = duration / grid.tick_period;
    if duration_ticks.round() > limits::MAX_SIMULATION_TICKS as f64 {
        return Err(invalid(
            "simulation.duration",
            seconds(duration),
            format!(
                "at most {} ticks of control.tick = {}",
                limits::MAX_SIMULATION_TICKS,
                seconds(grid.tick_period)
            ),
        ));
    }
    // A named model's weights are in its spec, validated with it.
    let paper = !matches!(problem.model, ModelKind::Named(_));
    let constraints = constraints::constraints(
        &raw.control,
        &constraints::Names {
            inputs: &problem.inputs,
            states: &problem.states,
            path: &problem.path,
            terminal: &problem.terminal,
        },
    )?;
    let disturbance = disturbance(&raw.disturbance)?;
    let estimator = super::estimator::estimator(&raw.estimator)?;
    let ocp = if paper { ocp(&raw.ocp)? } else { unused_ocp() };
    let ros2 = ros2::ros2(raw, &problem.model)?;
    let faults = faults(&raw.faults)?;
    if problem.plant.external && faults.sensor_dropout_rate > 0.0 {
        // The in-process plant drops its samples; a robot's come over the
        // link or ROS 2 and are never dropped here. Refused at any rate, as
        // a reload is: a rate of 1 asks for a dead sensor, and a run that
        // went on as if the key were not there would be no test of one.
        return Err(invalid(
            keys::faults::SENSOR_DROPOUT_RATE.name,
            faults.sensor_dropout_rate,
            "only the in-process plant drops samples: with an external plant no sample is ever dropped here; remove the key, or drop samples on the robot's side",
        ));
    }
    Ok(Config {
        model: problem.model,
        constraints,
        plant: problem.plant,
        disturbance,
        estimator,
        grid,
        ocp,
        control: ControlSpec {
            strategy: raw.control.strategy,
            max_consecutive_misses: raw.control.max_consecutive_misses,
        },
        simulation: SimulationSpec {
            duration,
            duration_ticks: duration_ticks.round() as u64,
            plan_delay_ticks: s.plan_delay_ticks,
        },
        reference: reference(&raw.reference, &problem.setpoint)?,
        realtime: realtime(&raw.realtime, grid.tick_period)?,
        faults,
        summary_interval: within(
            "report.summary_interval",
            raw.report.summary_interval,
            limits::SUMMARY_INTERVAL.0,
            limits::SUMMARY_INTERVAL.1,
            " s",
        )?,
        safety: safety(
            &raw.safety,
            ages,
            grid.tick_period,
            (&problem.initial_state, &problem.initial_units),
            problem.envelope,
            &raw.reference,
        )?,
        link: link(
            &raw.link.clone().unwrap_or_default(),
            grid.tick_period,
            problem.plant.state_rate,
        )?,
        ros2,
        log_level: log_level(&raw.report.log_level)?,
        control_socket: control_socket(raw.service.control_socket.as_deref())?,
    })
}
