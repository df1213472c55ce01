//! Raw config → typed [`Config`], refusing every inconsistent value.

use super::raw::{
    RawConfig, RawDisturbance, RawFaults, RawOcp, RawPlant, RawRealtime, RawReference,
};
use super::*;
use crate::model::{DoubleIntegrator, LinearModel};
use crate::ocp::terminal::{self, TerminalError};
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

fn plant(p: &RawPlant) -> Result<PlantSpec, ConfigError> {
    let x0: [f64; 4] = p.initial_state.as_slice().try_into().map_err(|_| {
        invalid(
            "plant.initial_state",
            format!("{:?}", p.initial_state),
            "expected 4 numbers (x1, x2, x3, x4)",
        )
    })?;
    if !x0.iter().all(|v| v.is_finite()) {
        return Err(invalid(
            "plant.initial_state",
            format!("{x0:?}"),
            "must be finite",
        ));
    }
    let unicycle_keys = [
        ("theta0", p.theta0),
        ("mass", p.mass),
        ("inertia", p.inertia),
        ("la", p.la),
    ];
    let kind = match p.kind.as_str() {
        "double_integrator" => {
            if let Some((k, v)) = unicycle_keys.iter().find(|(_, v)| v.is_some()) {
                let v = v.expect("found");
                return Err(invalid(
                    &format!("plant.{k}"),
                    v,
                    "only applies to kind = \"unicycle\"",
                ));
            }
            PlantKind::DoubleIntegrator
        }
        "unicycle" => {
            let need = |k: &str, v: Option<f64>| {
                v.ok_or_else(|| {
                    invalid(
                        &format!("plant.{k}"),
                        "(missing)",
                        "required for kind = \"unicycle\"",
                    )
                })
            };
            let theta0 = need("theta0", p.theta0)?;
            if !theta0.is_finite() {
                return Err(invalid("plant.theta0", theta0, "must be finite"));
            }
            PlantKind::Unicycle {
                params: UnicycleParams {
                    mass: positive("plant.mass", need("mass", p.mass)?)?,
                    inertia: positive("plant.inertia", need("inertia", p.inertia)?)?,
                    la: positive("plant.la", need("la", p.la)?)?,
                },
                theta0,
            }
        }
        other => {
            return Err(invalid(
                "plant.kind",
                format!("{other:?}"),
                "unknown plant (expected double_integrator or unicycle)",
            ));
        }
    };
    let substeps = p.substeps.unwrap_or(1);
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
    let given = [
        ("amplitude", d.amplitude.is_some()),
        ("accel", d.accel.is_some()),
        ("frequency", d.frequency.is_some()),
        ("phase", d.phase.is_some()),
        ("std", d.std.is_some()),
        ("hold", d.hold.is_some()),
        ("seed", d.seed.is_some()),
    ];
    let allowed: &[&str] = match d.kind.as_str() {
        "none" => &[],
        "paper" => &["amplitude"],
        "constant" => &["accel"],
        "sine" => &["amplitude", "frequency", "phase"],
        "gust" => &["std", "hold", "seed"],
        other => {
            return Err(invalid(
                "disturbance.kind",
                format!("{other:?}"),
                "unknown disturbance (expected none, paper, constant, sine or gust)",
            ));
        }
    };
    if let Some((k, _)) = given.iter().find(|(k, set)| *set && !allowed.contains(k)) {
        return Err(invalid(
            &format!("disturbance.{k}"),
            "(set)",
            format!("does not apply to kind = {:?}", d.kind),
        ));
    }
    let finite = |key: &str, v: f64| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(invalid(key, v, "must be finite"))
        }
    };
    let need = |key: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            invalid(
                key,
                "(missing)",
                format!("required for kind = {:?}", d.kind),
            )
        })
    };
    Ok(match d.kind.as_str() {
        "none" => Disturbance::None,
        "paper" => Disturbance::Paper {
            amplitude: finite("disturbance.amplitude", d.amplitude.unwrap_or(0.5))?,
        },
        "constant" => {
            let a = d.accel.clone().ok_or_else(|| {
                invalid(
                    "disturbance.accel",
                    "(missing)",
                    "required for kind = \"constant\"",
                )
            })?;
            let a: [f64; 2] = a
                .as_slice()
                .try_into()
                .ok()
                .filter(|a: &[f64; 2]| a.iter().all(|v| v.is_finite()))
                .ok_or_else(|| {
                    invalid(
                        "disturbance.accel",
                        format!("{a:?}"),
                        "expected 2 finite numbers (ax, ay)",
                    )
                })?;
            Disturbance::Constant {
                accel: Vector2::from(a),
            }
        }
        "sine" => Disturbance::Sine {
            amplitude: finite(
                "disturbance.amplitude",
                need("disturbance.amplitude", d.amplitude)?,
            )?,
            frequency: positive(
                "disturbance.frequency",
                need("disturbance.frequency", d.frequency)?,
            )?,
            phase: finite("disturbance.phase", d.phase.unwrap_or(0.0))?,
        },
        _ => {
            let std = need("disturbance.std", d.std)?;
            if !(std.is_finite() && std >= 0.0) {
                return Err(invalid(
                    "disturbance.std",
                    std,
                    "must be a non-negative number",
                ));
            }
            Disturbance::Gust {
                std,
                hold: positive("disturbance.hold", need("disturbance.hold", d.hold)?)?,
                seed: d.seed.unwrap_or(0),
            }
        }
    })
}

fn ocp(o: &RawOcp) -> Result<OcpSpec, ConfigError> {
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
    let q = spd_matrix::<4>("ocp.q", &o.q)?;
    let r = spd_matrix::<2>("ocp.r", &o.r)?;
    let model = DoubleIntegrator;
    let (a, b) = (model.a(), model.b());
    let care = terminal::care(&a, &b, &q, &r).map_err(|e| invalid("ocp.q", &o.q, e.to_string()))?;
    let lqr_gain = terminal::lqr_gain(&b, &r, &care);
    let (kind, p) = match o.terminal.kind.as_str() {
        "care" => {
            if let Some(k) = o.terminal.kappa {
                return Err(invalid(
                    "ocp.terminal.kappa",
                    k,
                    "only applies to kind = \"chen_allgower\"",
                ));
            }
            (TerminalKind::Care, care)
        }
        "chen_allgower" => {
            let kappa = o.terminal.kappa.ok_or_else(|| {
                invalid(
                    "ocp.terminal.kappa",
                    "(missing)",
                    "required for kind = \"chen_allgower\"",
                )
            })?;
            let p = terminal::chen_allgower(&a, &b, &q, &r, kappa).map_err(|e| match e {
                TerminalError::KappaOutOfRange { bound, .. } => invalid(
                    "ocp.terminal.kappa",
                    kappa,
                    format!("out of range: need 0 <= kappa < -max Re eig(A - BK) = {bound:.6}"),
                ),
                other => invalid("ocp.terminal.kappa", kappa, other.to_string()),
            })?;
            (TerminalKind::ChenAllgower { kappa }, p)
        }
        other => {
            return Err(invalid(
                "ocp.terminal.kind",
                format!("{other:?}"),
                "unknown terminal cost (expected chen_allgower or care)",
            ));
        }
    };
    Ok(OcpSpec {
        horizon,
        step,
        steps,
        q,
        r,
        terminal: kind,
        p,
        lqr_gain,
    })
}

/// Validates a whole raw config.
pub fn validate(raw: &RawConfig) -> Result<Config, ConfigError> {
    let plant = plant(&raw.plant)?;
    let model = match raw.model.kind.as_deref().unwrap_or("double_integrator") {
        "double_integrator" => ModelKind::DoubleIntegrator,
        "unicycle" => {
            if !matches!(plant.kind, PlantKind::Unicycle { .. }) {
                return Err(invalid(
                    "model.kind",
                    "\"unicycle\"",
                    "needs plant.kind = \"unicycle\" (its mass, inertia and la)",
                ));
            }
            ModelKind::Unicycle
        }
        other => {
            return Err(invalid(
                "model.kind",
                format!("{other:?}"),
                "unknown model (expected double_integrator or unicycle)",
            ));
        }
    };
    let bounds = bounds(&raw.control)?;
    let disturbance = disturbance(&raw.disturbance)?;
    let ocp = ocp(&raw.ocp)?;
    let c = &raw.control;
    let strategy: Strategy = c
        .strategy
        .parse()
        .map_err(|e: crate::control::UnknownStrategy| {
            invalid(
                "control.strategy",
                format!("{:?}", c.strategy),
                e.to_string(),
            )
        })?;
    let h = positive("control.sampling_period", c.sampling_period)?;
    if h > ocp.horizon {
        return Err(invalid(
            "control.sampling_period",
            h,
            format!("must not exceed ocp.horizon = {}", ocp.horizon),
        ));
    }
    ratio("control.sampling_period", h, ocp.step, "ocp.step")?;
    let tick = positive("control.tick", c.tick.unwrap_or(0.001))?;
    let ticks_per_step = ratio("ocp.step", ocp.step, tick, "control.tick")?;
    let ticks_per_interval = ratio("control.sampling_period", h, tick, "control.tick")?;
    let s = &raw.simulation;
    let duration = positive("simulation.duration", s.duration.unwrap_or(20.0))?;
    let duration_ticks = (duration / tick).round() as u64;
    Ok(Config {
        model,
        bounds,
        plant,
        disturbance,
        ocp,
        control: ControlSpec {
            strategy,
            sampling_period: h,
            tick,
            ticks_per_step,
            ticks_per_interval,
            max_consecutive_misses: c.max_consecutive_misses.unwrap_or(3),
        },
        simulation: SimulationSpec {
            duration,
            duration_ticks,
            plan_delay_ticks: s.plan_delay_ticks.unwrap_or(0),
        },
        reference: reference(&raw.reference)?,
        realtime: realtime(&raw.realtime)?,
        faults: faults(&raw.faults)?,
        summary_interval: positive(
            "report.summary_interval",
            raw.report.summary_interval.unwrap_or(10.0),
        )?,
    })
}

fn bounds(c: &super::raw::RawControl) -> Result<Option<crate::ocp::InputBounds<2>>, ConfigError> {
    let pair = |key: &str, v: &Vec<f64>| -> Result<Vector2<f64>, ConfigError> {
        let a: [f64; 2] = v
            .as_slice()
            .try_into()
            .ok()
            .filter(|a: &[f64; 2]| a.iter().all(|x| x.is_finite()))
            .ok_or_else(|| invalid(key, format!("{v:?}"), "expected 2 finite numbers"))?;
        Ok(Vector2::from(a))
    };
    match (&c.input_min, &c.input_max) {
        (None, None) => Ok(None),
        (Some(lo), Some(hi)) => {
            let (lo_v, hi_v) = (
                pair("control.input_min", lo)?,
                pair("control.input_max", hi)?,
            );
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
        let p: [f64; 2] = p
            .as_slice()
            .try_into()
            .ok()
            .filter(|p: &[f64; 2]| p.iter().all(|v| v.is_finite()))
            .ok_or_else(|| {
                invalid(
                    &key,
                    format!("{p:?}"),
                    "expected 2 finite numbers (p_x, p_y)",
                )
            })?;
        waypoints.push(Vector2::from(p));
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

fn priority(key: &str, p: Option<i32>, default: i32) -> Result<i32, ConfigError> {
    let p = p.unwrap_or(default);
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
    let spin_us = r.spin_us.unwrap_or(0.0);
    if !(spin_us.is_finite() && spin_us >= 0.0) {
        return Err(invalid(
            "realtime.spin_us",
            spin_us,
            "must be a non-negative number",
        ));
    }
    Ok(RealtimeSpec {
        pin: r.pin.unwrap_or(true),
        fast_core: r.fast_core.unwrap_or(1),
        plant_core: r.plant_core.unwrap_or(1),
        optimizer_core: r.optimizer_core.unwrap_or(0),
        fast_priority: priority("realtime.fast_priority", r.fast_priority, 80)?,
        plant_priority: priority("realtime.plant_priority", r.plant_priority, 70)?,
        optimizer_priority: priority("realtime.optimizer_priority", r.optimizer_priority, 0)?,
        mlockall: r.mlockall.unwrap_or(false),
        spin_ns: (spin_us * 1e3) as u64,
        timer_slack_ns: r.timer_slack_ns.unwrap_or(1).max(1),
    })
}

fn faults(f: &RawFaults) -> Result<FaultSpec, ConfigError> {
    let seconds = |key: &str, ms: Option<f64>| {
        let ms = ms.unwrap_or(0.0);
        if ms.is_finite() && ms >= 0.0 {
            Ok(ms / 1e3)
        } else {
            Err(invalid(
                key,
                ms,
                "must be a non-negative number of milliseconds",
            ))
        }
    };
    let rate = |key: &str, p: Option<f64>| {
        let p = p.unwrap_or(0.0);
        if (0.0..=1.0).contains(&p) {
            Ok(p)
        } else {
            Err(invalid(key, p, "must be a probability in [0, 1]"))
        }
    };
    let start = f.start.unwrap_or(0.0);
    if !(start.is_finite() && start >= 0.0) {
        return Err(invalid(
            "faults.start",
            start,
            "must be a non-negative number of seconds",
        ));
    }
    let stop = f.stop.unwrap_or(f64::INFINITY);
    if stop.is_nan() || stop < start {
        return Err(invalid(
            "faults.stop",
            stop,
            format!("must not be before faults.start = {start}"),
        ));
    }
    Ok(FaultSpec {
        solver_delay: seconds("faults.solver_delay_ms", f.solver_delay_ms)?,
        solver_jitter: seconds("faults.solver_jitter_ms", f.solver_jitter_ms)?,
        spike_every: f.spike_every.unwrap_or(0),
        spike: seconds("faults.spike_ms", f.spike_ms)?,
        failure_rate: rate("faults.failure_rate", f.failure_rate)?,
        nan_rate: rate("faults.nan_rate", f.nan_rate)?,
        sensor_dropout_rate: rate("faults.sensor_dropout_rate", f.sensor_dropout_rate)?,
        start,
        stop,
        seed: f.seed.unwrap_or(1),
    })
}
