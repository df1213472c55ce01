//! What only the daemon uses: thread placement, injected faults, the safe state, the link.

use super::super::raw::{RawFaults, RawLink, RawRealtime, RawReference, RawSafety};
use super::super::{ConfigError, FaultSpec, LinkSpec, RealtimeSpec, limits};
use super::check::{echo, invalid, seconds};
use crate::config::keys::{self, faults as k, realtime as rt, safety as s};
use crate::control::{ANGLE_UNIT, Envelope, SafetyConfig};

/// The safe state's times, in whole ticks, and its envelope, which must hold
/// the initial state and, with a margin ([`SafetyConfig::setpoint_limit`]),
/// every set point. Each time is given in seconds and becomes
/// `round(seconds / control.tick)` ticks, to the nearest whole tick (halves
/// away from zero); its range keeps `max_sample_age` and `recovery` at one
/// tick or more. `max_sample_age` (seconds) and the ticks after which a
/// sample is stale come from the state rate ([`super::rate`]). The envelope covers positions and speeds (`envelope`); an
/// angle of the initial state is bounded on its own
/// ([`limits::MAX_ANGLE`]).
pub(super) fn safety(
    r: &RawSafety,
    (max_sample_age, stale_ticks): (f64, u64),
    tick: f64,
    (initial_state, units): (&[f64], &[&str]),
    envelope: Envelope,
    reference: &RawReference,
) -> Result<SafetyConfig, ConfigError> {
    let max_state = s::MAX_STATE.check(r.max_state)?;
    let ticks =
        |key: &keys::Key<f64>, v: f64| key.check_ticks(v, tick).map(|v| (v / tick).round() as u64);
    let max_sample_age = ticks(&s::MAX_SAMPLE_AGE, max_sample_age)?;
    let cfg = SafetyConfig {
        max_sample_age,
        // A sample old enough to trip the safe state is stale, whatever the
        // rate says.
        stale_ticks: stale_ticks.min(max_sample_age),
        hold_ticks: ticks(&s::HOLD, r.hold)?,
        recovery_ticks: ticks(&s::RECOVERY, r.recovery)?,
        max_state,
        envelope,
    };
    for (i, (v, unit)) in initial_state.iter().zip(units).enumerate() {
        if *unit == ANGLE_UNIT && !(v.is_finite() && v.abs() <= limits::MAX_ANGLE) {
            return Err(invalid(
                &format!("plant.initial_state[{i}]"),
                echo(v.to_string()),
                format!(
                    "an angle must be finite and within ±{} rad",
                    limits::MAX_ANGLE
                ),
            ));
        }
    }
    let initial = Envelope::of_units(units.iter().copied());
    let x0 = SafetyConfig {
        envelope: initial,
        ..cfg
    }
    .envelope_norm(initial_state);
    if x0 >= max_state {
        return Err(invalid(
            "plant.initial_state",
            echo(format!("{initial_state:?}")),
            format!(
                "the norm of its positions and speeds {} is outside safety.max_state = {max_state}",
                echo(x0.to_string())
            ),
        ));
    }
    for (i, p) in reference.waypoints.iter().flatten().enumerate() {
        let norm = p.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !cfg.holds_setpoint(norm) {
            return Err(invalid(
                &format!("reference.waypoints[{i}]"),
                format!("{p:?}"),
                cfg.outside_margin(),
            ));
        }
    }
    Ok(cfg)
}

/// `[link]`: addresses parsed, the timeout at least one tick.
/// `[link]`, its timeout left out: 0.02 s, or [`limits::STALE_PERIODS`]
/// periods of the declared state `rate` when that is longer, since each
/// input answers a state up to a period old and a robot refuses one older
/// than the timeout (at 50 Hz the 20 ms default refused a quarter of them).
pub(super) fn link(r: &RawLink, tick: f64, rate: Option<f64>) -> Result<LinkSpec, ConfigError> {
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
    let timeout = r.timeout.unwrap_or_else(|| {
        rate.map_or(DEFAULT_TIMEOUT, |r| {
            DEFAULT_TIMEOUT
                .max(limits::STALE_PERIODS / r)
                .min(limits::MAX_SAFETY_TIME)
        })
    });
    let timeout = keys::link::TIMEOUT.check_ticks(timeout, tick)?;
    if r.key_file.as_deref() == Some("") {
        return Err(invalid(
            "link.key_file",
            "\"\"",
            "expected the path of a key file, or no key_file at all",
        ));
    }
    Ok(LinkSpec {
        listen,
        allow,
        timeout_ns: (timeout * 1e9).round() as u64,
        key_file: r.key_file.as_ref().map(Into::into),
    })
}

/// `link.timeout` left out, without a declared rate (or with a fast one), s.
const DEFAULT_TIMEOUT: f64 = 0.02;

pub(super) fn realtime(r: &RawRealtime, tick: f64) -> Result<RealtimeSpec, ConfigError> {
    let spin_us = rt::SPIN_US.check_ticks(r.spin_us, tick)?;
    Ok(RealtimeSpec {
        pin: r.pin,
        fast_core: r.fast_core,
        plant_core: r.plant_core,
        optimizer_core: r.optimizer_core,
        fast_priority: rt::FAST_PRIORITY.check(r.fast_priority)?,
        plant_priority: rt::PLANT_PRIORITY.check(r.plant_priority)?,
        optimizer_priority: rt::OPTIMIZER_PRIORITY.check(r.optimizer_priority)?,
        mlockall: r.mlockall,
        spin_ns: (spin_us * 1e3) as u64,
        timer_slack_ns: r.timer_slack_ns,
    })
}

pub(super) fn faults(f: &RawFaults) -> Result<FaultSpec, ConfigError> {
    let in_seconds = |key: &keys::Key<f64>, ms: f64| key.check(ms).map(|ms| ms / 1e3);
    let start = k::START.check(f.start)?;
    if f.stop.is_nan() || f.stop < start {
        return Err(invalid(
            "faults.stop",
            seconds(f.stop),
            format!("must not be before faults.start = {}", seconds(start)),
        ));
    }
    Ok(FaultSpec {
        solver_delay: in_seconds(&k::SOLVER_DELAY_MS, f.solver_delay_ms)?,
        solver_jitter: in_seconds(&k::SOLVER_JITTER_MS, f.solver_jitter_ms)?,
        spike_every: f.spike_every,
        spike: in_seconds(&k::SPIKE_MS, f.spike_ms)?,
        failure_rate: k::FAILURE_RATE.check(f.failure_rate)?,
        nan_rate: k::NAN_RATE.check(f.nan_rate)?,
        sensor_dropout_rate: k::SENSOR_DROPOUT_RATE.check(f.sensor_dropout_rate)?,
        fast_stall: in_seconds(&k::FAST_STALL_MS, f.fast_stall_ms)?,
        start,
        stop: f.stop,
        seed: f.seed,
    })
}

/// A `tracing` filter that parses.
pub(super) fn log_level(level: &str) -> Result<String, ConfigError> {
    tracing_subscriber::EnvFilter::builder()
        .parse(level)
        .map(|_| level.to_string())
        .map_err(|e| invalid("report.log_level", format!("{level:?}"), e.to_string()))
}

/// A path a Unix socket can be bound at: not empty, short enough for
/// `sun_path` (108 bytes with its NUL), without a NUL.
pub(super) fn control_socket(
    path: Option<&str>,
) -> Result<Option<std::path::PathBuf>, ConfigError> {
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
