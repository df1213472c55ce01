//! Raw config → typed [`Config`], refusing every out-of-range or
//! inconsistent value: each value is accepted as written or refused with one
//! line naming its key; nothing is coerced. Which keys exist for which `kind`
//! is already settled by the raw structs.

mod runtime;
mod system;

use super::raw::{RawConfig, RawControl, RawModel, RawOcp, RawReference};
use super::*;
use crate::config::limits;
use crate::control::{MAX_WAYPOINTS, Reference};
use nalgebra::Vector2;
use runtime::{faults, link, realtime, safety};
use std::fmt::Display;
use system::{disturbance, non_negative, numbers, ocp, plant};

pub(super) fn invalid(key: &str, value: impl Display, reason: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        key: key.into(),
        value: echo(value.to_string()),
        reason: reason.into(),
    }
}

/// A value as an error message shows it: a long number with 6 significant
/// digits, anything else cut at [`limits::MAX_ECHO_CHARS`].
pub fn echo(value: String) -> String {
    let value = match value.parse::<f64>() {
        Ok(v) if value.len() > 12 && v.is_finite() => format!("{v:.5e}"),
        _ => value,
    };
    if value.chars().count() <= limits::MAX_ECHO_CHARS {
        return value;
    }
    let cut: String = value.chars().take(limits::MAX_ECHO_CHARS).collect();
    format!("{cut}…")
}

/// `v` when it lies in [lo, hi], else the one-line error naming the range.
pub(super) fn within(key: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<f64, ConfigError> {
    if v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(invalid(
            key,
            v,
            format!("must be between {lo} and {hi}{unit}"),
        ))
    }
}

pub(super) fn positive(key: &str, v: f64) -> Result<f64, ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(key, v, "must be a positive number"))
    }
}

/// `whole / part` when it is a whole number (to 1e-9 relative), else an error
/// naming `key`.
fn ratio(key: &str, whole: f64, part: f64, what: &str) -> Result<u64, ConfigError> {
    let n = (whole / part).round();
    if n >= 1.0 && (n * part - whole).abs() <= 1e-9 * whole {
        Ok(n as u64)
    } else {
        Err(invalid(
            key,
            whole,
            format!("must be a whole multiple of {what} = {part}"),
        ))
    }
}

/// T, Δ, h and the tick, each a whole multiple of the next.
fn grid(o: &RawOcp, c: &RawControl) -> Result<Grid, ConfigError> {
    let horizon = positive("ocp.horizon", o.horizon)?;
    let step = positive("ocp.step", o.step)?;
    if step > horizon {
        return Err(invalid(
            "ocp.step",
            step,
            format!("must not exceed ocp.horizon = {horizon}"),
        ));
    }
    let steps = ratio("ocp.horizon", horizon, step, "ocp.step")?;
    let steps = usize::try_from(steps).unwrap_or(usize::MAX);
    let memory = limits::plan_memory(steps);
    if memory > limits::MAX_PLAN_MEMORY {
        return Err(invalid(
            "ocp.horizon",
            horizon,
            format!(
                "{} grid steps of ocp.step = {step} need about {} MiB of plan buffers (at most {} MiB)",
                echo(steps.to_string()),
                echo((memory >> 20).to_string()),
                limits::MAX_PLAN_MEMORY >> 20
            ),
        ));
    }
    let h = positive("control.sampling_period", c.sampling_period)?;
    if h > horizon {
        return Err(invalid(
            "control.sampling_period",
            h,
            format!("must not exceed ocp.horizon = {horizon}"),
        ));
    }
    ratio("control.sampling_period", h, step, "ocp.step")?;
    let tick = within(
        "control.tick",
        c.tick,
        limits::MIN_TICK,
        limits::MAX_TICK,
        " s",
    )?;
    Ok(Grid {
        tick_period: tick,
        grid_step: step,
        sampling_period: h,
        horizon,
        ticks_per_step: ratio("ocp.step", step, tick, "control.tick")?,
        ticks_per_interval: ratio("control.sampling_period", h, tick, "control.tick")?,
        steps,
    })
}

/// Validates a whole raw config.
pub fn validate(raw: &RawConfig) -> Result<Config, ConfigError> {
    let plant = plant(&raw.plant)?;
    let model = match raw.model {
        RawModel::DoubleIntegrator => ModelKind::DoubleIntegrator,
        RawModel::Unicycle => {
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
    let duration = positive("simulation.duration", s.duration)?;
    let duration_ticks = duration / grid.tick_period;
    if duration_ticks.round() > limits::MAX_SIMULATION_TICKS as f64 {
        return Err(invalid(
            "simulation.duration",
            duration,
            format!(
                "at most {} ticks of control.tick = {}",
                limits::MAX_SIMULATION_TICKS,
                grid.tick_period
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

/// A `tracing` filter that parses.
fn log_level(level: &str) -> Result<String, ConfigError> {
    tracing_subscriber::EnvFilter::builder()
        .parse(level)
        .map(|_| level.to_string())
        .map_err(|e| invalid("report.log_level", format!("{level:?}"), e.to_string()))
}

/// A path a Unix socket can be bound at: not empty, short enough for
/// `sun_path` (108 bytes with its NUL), without a NUL.
fn control_socket(path: Option<&str>) -> Result<Option<std::path::PathBuf>, ConfigError> {
    let Some(p) = path else { return Ok(None) };
    let key = "service.control_socket";
    if p.is_empty() || p.contains('\0') {
        return Err(invalid(key, format!("{p:?}"), "must be a file path"));
    }
    if p.len() > limits::MAX_SOCKET_PATH {
        return Err(invalid(
            key,
            format!("({} bytes)", p.len()),
            format!(
                "a Unix socket path is at most {} bytes",
                limits::MAX_SOCKET_PATH
            ),
        ));
    }
    Ok(Some(p.into()))
}

fn bounds(c: &RawControl) -> Result<Option<crate::ocp::InputBounds<2>>, ConfigError> {
    match (&c.input_min, &c.input_max) {
        (None, None) => Ok(None),
        (Some(lo), Some(hi)) => {
            let lo_v = Vector2::from(numbers::<2>("control.input_min", lo, "one per input")?);
            let hi_v = Vector2::from(numbers::<2>("control.input_max", hi, "one per input")?);
            if (0..2).any(|i| lo_v[i] >= hi_v[i]) {
                return Err(invalid(
                    "control.input_max",
                    format!("{hi:?}"),
                    format!("must exceed control.input_min = {lo:?} in every component"),
                ));
            }
            if (0..2).any(|i| lo_v[i] > 0.0 || hi_v[i] < 0.0) {
                return Err(invalid(
                    "control.input_min",
                    format!("{lo:?}"),
                    "U must contain u = 0 (the set point's input)",
                ));
            }
            Ok(Some(crate::ocp::InputBounds { lo: lo_v, hi: hi_v }))
        }
        (Some(_), None) => Err(invalid(
            "control.input_max",
            "(missing)",
            "required with control.input_min",
        )),
        (None, Some(_)) => Err(invalid(
            "control.input_min",
            "(missing)",
            "required with control.input_max",
        )),
    }
}

pub(crate) fn reference(r: &RawReference) -> Result<Reference, ConfigError> {
    let raw = r.waypoints.clone().unwrap_or_default();
    let mut waypoints = Vec::with_capacity(raw.len());
    for (i, p) in raw.iter().enumerate() {
        let key = format!("reference.waypoints[{i}]");
        waypoints.push(Vector2::from(numbers::<2>(&key, p, "p_x, p_y")?));
    }
    let dwell = match (r.dwell, waypoints.is_empty()) {
        (Some(d), false) => positive("reference.dwell", d)?,
        (None, false) => {
            return Err(invalid(
                "reference.dwell",
                "(missing)",
                "required with reference.waypoints",
            ));
        }
        (Some(d), true) => return Err(invalid("reference.dwell", d, "needs reference.waypoints")),
        (None, true) => 1.0,
    };
    Reference::new(&waypoints, dwell).map_err(|e| {
        invalid(
            "reference.waypoints",
            format!("({} points)", e.0),
            format!("at most {MAX_WAYPOINTS}"),
        )
    })
}
