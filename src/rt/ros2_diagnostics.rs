//! A summary as a `diagnostic_msgs/DiagnosticArray`: one status named
//! `rhcd: controller` whose values are the summary's fields as `ctl stats`
//! gives them (the verdict among them), and whose level says what an operator should do: OK, WARN (a
//! deadline miss, an unconverged plan or stale samples on more than 1 % of
//! the ticks since the summary before) or ERROR (the safe state, now or since the summary before). The
//! level judges the last interval; the run's verdict, which judges the
//! whole run, is in the message and the values.

use super::verdict::MAX_STALE_FRACTION;
use super::{Stats, Summary};
use crate::ros2::msg::{DiagnosticArray, DiagnosticStatus, Header, KeyValue, Time};

/// `DiagnosticStatus.OK`.
pub const OK: u8 = 0;
/// `DiagnosticStatus.WARN`.
pub const WARN: u8 = 1;
/// `DiagnosticStatus.ERROR`.
pub const ERROR: u8 = 2;
/// The status's name.
pub const NAME: &str = "rhcd: controller";

/// The level and its one line, from `s` and the summary before it.
fn level(s: &Summary, before: Option<&Summary>, stopped: bool) -> (u8, String) {
    let since = |f: fn(&Summary) -> u64| f(s) - before.map_or(0, f).min(f(s));
    let trips = since(|s| s.safety_trips);
    if stopped || trips > 0 {
        let cause = s.last_trip.map_or("none", |c| c.name());
        return (
            ERROR,
            format!("safe state (last trip: {cause}; {trips} trips since the last summary)"),
        );
    }
    let misses = since(|s| s.deadline_misses);
    let unconverged = since(|s| s.unconverged_plans);
    let stale = since(|s| s.stale_samples);
    let ticks = since(|s| s.cycles);
    // The verdict's rule, on the interval: a sample is stale only once older
    // than 3 periods of the state rate (the ticks between two states of a
    // 50 Hz robot are not), and a few stale ones are the robot's jitter,
    // more than 1 % a link in trouble.
    let stale_too_many = stale as f64 > MAX_STALE_FRACTION * ticks as f64;
    if misses > 0 || unconverged > 0 || stale_too_many {
        return (
            WARN,
            format!(
                "{misses} deadline misses, {unconverged} unconverged plans, {stale} stale samples (older than 3 state periods) in {ticks} ticks since the last summary"
            ),
        );
    }
    (
        OK,
        format!(
            "no deadline miss, unconverged plan, trip or sample older than 3 state periods since the last summary (the run so far: {})",
            s.verdict()
        ),
    )
}

/// The diagnostics of `s` (the summary before: `before`; the fast loop in
/// its safe state now: `stopped`), from the node `hardware_id`.
pub fn diagnostics(
    s: &Summary,
    before: Option<&Summary>,
    stopped: bool,
    hardware_id: &str,
) -> DiagnosticArray {
    let (level, message) = level(s, before, stopped);
    let values = match serde_json::to_value(Stats::of(s)) {
        Ok(serde_json::Value::Object(fields)) => fields
            .into_iter()
            .map(|(key, v)| KeyValue {
                key,
                value: match v {
                    serde_json::Value::String(t) => t,
                    other => other.to_string(),
                },
            })
            .collect(),
        _ => Vec::new(),
    };
    DiagnosticArray {
        header: Header {
            stamp: Time::from_ns(
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| d.as_nanos() as u64),
            ),
            frame_id: String::new(),
        },
        status: vec![DiagnosticStatus {
            level,
            name: NAME.to_string(),
            message,
            hardware_id: hardware_id.to_string(),
            values,
        }],
    }
}
