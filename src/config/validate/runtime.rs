//! What only the daemon uses: thread placement, injected faults, the safe state, the link.

use super::super::raw::{RawFaults, RawLink, RawRealtime, RawReference, RawSafety};
use super::super::{FaultSpec, LinkSpec, PlantSpec, RealtimeSpec};
use super::{ConfigError, echo, invalid, non_negative, positive, within};
use crate::config::limits;
use crate::control::SafetyConfig;

/// The safe state's times, in whole ticks, and its envelope, which must hold
/// the initial state and every set point.
pub(super) fn safety(
    r: &RawSafety,
    tick: f64,
    plant: &PlantSpec,
    reference: &RawReference,
) -> Result<SafetyConfig, ConfigError> {
    let max_state = positive("safety.max_state", r.max_state)?;
    let x0 = plant.initial_state.norm();
    if x0 >= max_state {
        return Err(invalid(
            "plant.initial_state",
            echo(format!("{:?}", plant.initial_state.as_slice())),
            format!(
                "its norm {} is outside safety.max_state = {max_state}",
                echo(x0.to_string())
            ),
        ));
    }
    for (i, p) in reference.waypoints.iter().flatten().enumerate() {
        let norm = p.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm >= max_state {
            return Err(invalid(
                &format!("reference.waypoints[{i}]"),
                format!("{p:?}"),
                format!("outside safety.max_state = {max_state}"),
            ));
        }
    }
    let ticks = |key: &str, v: f64, min_ticks: f64| {
        within(key, v, min_ticks * tick, limits::MAX_SAFETY_TIME, " s")
            .map(|v| (v / tick).round() as u64)
    };
    Ok(SafetyConfig {
        max_sample_age: ticks("safety.max_sample_age", r.max_sample_age, 1.0)?,
        hold_ticks: ticks("safety.hold", r.hold, 0.0)?,
        recovery_ticks: ticks("safety.recovery", r.recovery, 1.0)?,
        max_state,
    })
}

/// `[link]`: addresses parsed, the timeout at least one tick.
pub(super) fn link(r: &RawLink, tick: f64) -> Result<LinkSpec, ConfigError> {
    let listen = r.listen.parse().map_err(|_| {
        invalid(
            "link.listen",
            format!("{:?}", r.listen),
            "expected host:port with a numeric host, e.g. 127.0.0.1:7600",
        )
    })?;
    if r.allow.is_empty() {
        return Err(invalid(
            "link.allow",
            "[]",
            "must name at least one source address, e.g. [\"127.0.0.1\"]",
        ));
    }
    let mut allow = Vec::with_capacity(r.allow.len());
    for (i, a) in r.allow.iter().enumerate() {
        allow.push(a.parse().map_err(|_| {
            invalid(
                &format!("link.allow[{i}]"),
                format!("{a:?}"),
                "expected an IP address, e.g. \"127.0.0.1\"",
            )
        })?);
    }
    let timeout = within(
        "link.timeout",
        r.timeout,
        tick,
        limits::MAX_SAFETY_TIME,
        " s",
    )?;
    Ok(LinkSpec {
        listen,
        allow,
        timeout_ns: (timeout * 1e9).round() as u64,
    })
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

pub(super) fn realtime(r: &RawRealtime, tick: f64) -> Result<RealtimeSpec, ConfigError> {
    let spin_us = non_negative("realtime.spin_us", r.spin_us, "")?;
    if spin_us * 1e-6 >= tick {
        return Err(invalid(
            "realtime.spin_us",
            spin_us,
            format!(
                "must be shorter than control.tick = {tick} s (the spin would starve the plant thread)"
            ),
        ));
    }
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

pub(super) fn faults(f: &RawFaults) -> Result<FaultSpec, ConfigError> {
    let seconds =
        |key: &str, ms: f64| within(key, ms, 0.0, limits::MAX_FAULT_MS, " ms").map(|ms| ms / 1e3);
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
        fast_stall: seconds("faults.fast_stall_ms", f.fast_stall_ms)?,
        start,
        stop: f.stop,
        seed: f.seed,
    })
}
