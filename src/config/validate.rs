//! Raw config → typed [`Config`], refusing every out-of-range or
//! inconsistent value: each value is accepted as written or refused with one
//! line naming its key; nothing is coerced. Which keys exist for which `kind`
//! is already settled by the raw structs.

use super::raw::{
    RawConfig, RawControl, RawDisturbance, RawFaults, RawModel, RawOcp, RawPlant, RawRealtime,
    RawReference, RawTerminal,
};
use super::*;
use nalgebra::{SMatrix, Vector2, Vector4};
use std::fmt::Display;

fn invalid(key: &str, value: impl Display, reason: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        key: key.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

fn positive(key: &str, v: f64) -> Result<f64, ConfigError> {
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

/// A list (the diagonal) or a list of N rows of N numbers, symmetric positive-definite.
fn spd_matrix<const N: usize>(
    key: &str,
    v: &toml::Value,
) -> Result<SMatrix<f64, N, N>, ConfigError> {
    let number = |x: &toml::Value| x.as_float().or_else(|| x.as_integer().map(|i| i as f64));
    let shape = || {
        invalid(
            key,
            v,
            format!("expected {N} numbers (the diagonal) or {N} rows of {N}"),
        )
    };
    let list = v.as_array().ok_or_else(shape)?;
    let mut m = SMatrix::<f64, N, N>::zeros();
    if list.len() != N {
        return Err(shape());
    }
    if list.iter().all(|x| number(x).is_some()) {
        for (i, x) in list.iter().enumerate() {
            m[(i, i)] = number(x).expect("checked");
        }
    } else {
        for (i, row) in list.iter().enumerate() {
            let row = row.as_array().filter(|r| r.len() == N).ok_or_else(shape)?;
            for (j, x) in row.iter().enumerate() {
                m[(i, j)] = number(x).ok_or_else(shape)?;
            }
        }
    }
    let symmetric = (m - m.transpose()).amax() <= 1e-12 * m.amax().max(1.0);
    if !m.iter().all(|x| x.is_finite()) || !symmetric || m.cholesky().is_none() {
        return Err(invalid(key, v, "must be symmetric positive-definite"));
    }
    Ok(m)
}

/// `n` finite numbers at `key`, or the one-line error naming `what` they are.
fn numbers<const N: usize>(key: &str, v: &[f64], what: &str) -> Result<[f64; N], ConfigError> {
    v.try_into()
        .ok()
        .filter(|a: &[f64; N]| a.iter().all(|x| x.is_finite()))
        .ok_or_else(|| {
            invalid(
                key,
                format!("{v:?}"),
                format!("expected {N} finite numbers ({what})"),
            )
        })
}

fn finite(key: &str, v: f64) -> Result<f64, ConfigError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(key, v, "must be finite"))
    }
}

fn non_negative(key: &str, v: f64, unit: &str) -> Result<f64, ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(invalid(
            key,
            v,
            format!("must be a non-negative number{unit}"),
        ))
    }
}

fn plant(p: &RawPlant) -> Result<PlantSpec, ConfigError> {
    let (initial_state, substeps, kind) = match p {
        RawPlant::DoubleIntegrator {
            initial_state,
            substeps,
        } => (initial_state, *substeps, PlantKind::DoubleIntegrator),
        RawPlant::Unicycle {
            initial_state,
            substeps,
            theta0,
            mass,
            inertia,
            la,
        } => (
            initial_state,
            *substeps,
            PlantKind::Unicycle {
                params: UnicycleParams {
                    mass: positive("plant.mass", *mass)?,
                    inertia: positive("plant.inertia", *inertia)?,
                    la: positive("plant.la", *la)?,
                },
                theta0: finite("plant.theta0", *theta0)?,
            },
        ),
    };
    let x0 = numbers::<4>("plant.initial_state", initial_state, "x1, x2, x3, x4")?;
    if substeps == 0 {
        return Err(invalid("plant.substeps", 0, "must be at least 1"));
    }
    Ok(PlantSpec {
        kind,
        initial_state: Vector4::from(x0),
        substeps,
    })
}

fn disturbance(d: &RawDisturbance) -> Result<Disturbance, ConfigError> {
    Ok(match d {
        RawDisturbance::None => Disturbance::None,
        RawDisturbance::Paper { amplitude } => Disturbance::Paper {
            amplitude: finite("disturbance.amplitude", *amplitude)?,
        },
        RawDisturbance::Constant { accel } => Disturbance::Constant {
            accel: Vector2::from(numbers::<2>("disturbance.accel", accel, "ax, ay")?),
        },
        RawDisturbance::Sine {
            amplitude,
            frequency,
            phase,
        } => Disturbance::Sine {
            amplitude: finite("disturbance.amplitude", *amplitude)?,
            frequency: positive("disturbance.frequency", *frequency)?,
            phase: finite("disturbance.phase", *phase)?,
        },
        RawDisturbance::Gust { std, hold, seed } => Disturbance::Gust {
            std: non_negative("disturbance.std", *std, "")?,
            hold: positive("disturbance.hold", *hold)?,
            seed: *seed,
        },
    })
}

fn ocp(o: &RawOcp) -> Result<OcpSpec, ConfigError> {
    let terminal = match o.terminal {
        RawTerminal::Care => TerminalKind::Care,
        RawTerminal::ChenAllgower { kappa } => TerminalKind::ChenAllgower {
            kappa: finite("ocp.terminal.kappa", kappa)?,
        },
    };
    Ok(OcpSpec {
        q: spd_matrix::<4>("ocp.q", &o.q)?,
        r: spd_matrix::<2>("ocp.r", &o.r)?,
        terminal,
    })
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
    let steps = ratio("ocp.horizon", horizon, step, "ocp.step")? as usize;
    let h = positive("control.sampling_period", c.sampling_period)?;
    if h > horizon {
        return Err(invalid(
            "control.sampling_period",
            h,
            format!("must not exceed ocp.horizon = {horizon}"),
        ));
    }
    ratio("control.sampling_period", h, step, "ocp.step")?;
    let tick = positive("control.tick", c.tick)?;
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
                    "needs plant.kind = \"unicycle\" (its mass, inertia and la)",
                ));
            }
            ModelKind::Unicycle
        }
    };
    let grid = grid(&raw.ocp, &raw.control)?;
    let s = &raw.simulation;
    let duration = positive("simulation.duration", s.duration)?;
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
            duration_ticks: (duration / grid.tick_period).round() as u64,
            plan_delay_ticks: s.plan_delay_ticks,
        },
        reference: reference(&raw.reference)?,
        realtime: realtime(&raw.realtime)?,
        faults: faults(&raw.faults)?,
        summary_interval: positive("report.summary_interval", raw.report.summary_interval)?,
    })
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

fn reference(r: &RawReference) -> Result<ReferenceSpec, ConfigError> {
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
    Ok(ReferenceSpec { waypoints, dwell })
}

fn priority(key: &str, p: i32) -> Result<i32, ConfigError> {
    if (0..=99).contains(&p) {
        Ok(p)
    } else {
        Err(invalid(
            key,
            p,
            "must be 0 (normal scheduling) or a SCHED_FIFO priority 1..=99",
        ))
    }
}

fn realtime(r: &RawRealtime) -> Result<RealtimeSpec, ConfigError> {
    let spin_us = non_negative("realtime.spin_us", r.spin_us, "")?;
    Ok(RealtimeSpec {
        pin: r.pin,
        fast_core: r.fast_core,
        plant_core: r.plant_core,
        optimizer_core: r.optimizer_core,
        fast_priority: priority("realtime.fast_priority", r.fast_priority)?,
        plant_priority: priority("realtime.plant_priority", r.plant_priority)?,
        optimizer_priority: priority("realtime.optimizer_priority", r.optimizer_priority)?,
        mlockall: r.mlockall,
        spin_ns: (spin_us * 1e3) as u64,
        timer_slack_ns: r.timer_slack_ns,
    })
}

fn faults(f: &RawFaults) -> Result<FaultSpec, ConfigError> {
    let seconds = |key: &str, ms: f64| non_negative(key, ms, " of milliseconds").map(|ms| ms / 1e3);
    let rate = |key: &str, p: f64| {
        if (0.0..=1.0).contains(&p) {
            Ok(p)
        } else {
            Err(invalid(key, p, "must be a probability in [0, 1]"))
        }
    };
    let start = non_negative("faults.start", f.start, " of seconds")?;
    if f.stop.is_nan() || f.stop < start {
        return Err(invalid(
            "faults.stop",
            f.stop,
            format!("must not be before faults.start = {start}"),
        ));
    }
    Ok(FaultSpec {
        solver_delay: seconds("faults.solver_delay_ms", f.solver_delay_ms)?,
        solver_jitter: seconds("faults.solver_jitter_ms", f.solver_jitter_ms)?,
        spike_every: f.spike_every,
        spike: seconds("faults.spike_ms", f.spike_ms)?,
        failure_rate: rate("faults.failure_rate", f.failure_rate)?,
        nan_rate: rate("faults.nan_rate", f.nan_rate)?,
        sensor_dropout_rate: rate("faults.sensor_dropout_rate", f.sensor_dropout_rate)?,
        start,
        stop: f.stop,
        seed: f.seed,
    })
}
