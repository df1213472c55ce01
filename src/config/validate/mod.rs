//! Raw config → typed [`Config`], refusing every out-of-range or
//! inconsistent value: each value is accepted as written or refused with one
//! line naming its key; nothing is coerced. Which keys exist for which `kind`
//! is already settled by the raw structs.
//!
//! This file is the order in which the sections are validated (a section
//! that needs another's value, such as the tick, comes after it); the
//! sections are in [`system`] (the plant, its disturbance, the OCP's weights),
//! [`control`] (the grid, the bounds, the set points) and [`runtime`] (what
//! only the daemon uses), and the checks they are made of in [`check`].

pub(super) mod check;
mod control;
mod runtime;
mod system;

pub use check::echo;

use super::raw::{RawConfig, RawModel};
use super::*;
use crate::config::{keys, limits};
use check::{invalid, seconds, within};
use control::{bounds, grid, reference};
use runtime::{control_socket, faults, link, log_level, realtime, safety};
use system::{disturbance, ocp, plant};

/// Validates a whole raw config.
pub fn validate(raw: &RawConfig) -> Result<Config, ConfigError> {
    let plant = plant(&raw.plant)?;
    let model = match raw.model {
        RawModel::DoubleIntegrator {} => ModelKind::DoubleIntegrator,
        RawModel::Unicycle {} => {
            if !matches!(plant.kind, PlantKind::Unicycle { .. }) {
                return Err(invalid(
                    "model.kind",
                    "\"unicycle\"",
                    "needs plant.kind = \"unicycle\" (or an external plant whose plant.robot is one: its mass, inertia and la)",
                ));
            }
            ModelKind::Unicycle
        }
    };
    let grid = grid(&raw.ocp, &raw.control)?;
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
    Ok(Config {
        model,
        bounds: bounds(&raw.control)?,
        plant,
        disturbance: disturbance(&raw.disturbance)?,
        grid,
        ocp: ocp(&raw.ocp)?,
        control: ControlSpec {
            strategy: raw.control.strategy,
            max_consecutive_misses: raw.control.max_consecutive_misses,
        },
        simulation: SimulationSpec {
            duration,
            duration_ticks: duration_ticks.round() as u64,
            plan_delay_ticks: s.plan_delay_ticks,
        },
        reference: reference(&raw.reference)?,
        realtime: realtime(&raw.realtime, grid.tick_period)?,
        faults: faults(&raw.faults)?,
        summary_interval: within(
            "report.summary_interval",
            raw.report.summary_interval,
            limits::SUMMARY_INTERVAL.0,
            limits::SUMMARY_INTERVAL.1,
            " s",
        )?,
        safety: safety(&raw.safety, grid.tick_period, &plant, &raw.reference)?,
        link: link(&raw.link, grid.tick_period)?,
        log_level: log_level(&raw.report.log_level)?,
        control_socket: control_socket(raw.service.control_socket.as_deref())?,
    })
}
