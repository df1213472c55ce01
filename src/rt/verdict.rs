//! The one-word answer to "did the run work?": `healthy`, `degraded: <why>`
//! or `failed: <why>`, a pure function of the [`Summary`].
//!
//! The thresholds, and why:
//!
//! - **failed** — the run did not control the plant to the end:
//!   - a fatal safety trip (the state left the envelope or turned non-finite,
//!     a thread died or stalled): the daemon stopped;
//!   - a non-finite input was applied (`non_finite_inputs` must stay 0);
//!   - every solve failed: no interval due got a plan, and solves failed
//!     ([`every_solve_failed`]): the terminal law alone held the plant.
//! - **degraded** — control went on, but not as designed:
//!   - deadline misses above [`MAX_MISS_FRACTION`] (1 %) of the intervals
//!     due: each miss runs an interval on a stale plan or the terminal law,
//!     and Proposition 1's bound assumes plans arrive; a rare miss on a
//!     shared machine is tolerated;
//!   - skipped periods (`missed_periods`) above [`MAX_SKIP_FRACTION`] (1 %)
//!     of the ticks: each holds the input one more tick than designed;
//!   - stale samples above [`MAX_STALE_FRACTION`] (1 %) of the ticks: the
//!     fast loop regulated on states older than 3 periods of the state rate
//!     (`plant.state_rate`, `ros2.state_rate`; a tick when not declared). A
//!     tick between two states of a robot slower than the tick is not
//!     stale: the fast loop carries the last state to it with the model;
//!   - the wake-up latency's 99th percentile above half a tick
//!     ([`MAX_LATENCY_TICKS`]): one input in a hundred written late by a
//!     sizeable part of its period, which the virtual-time design does not
//!     model. The largest latency is not judged: a kernel without
//!     PREEMPT_RT has outliers of milliseconds (an hour's soak on a 2-core
//!     VM: 41 ms at a 1 ms tick) that would mark every long run degraded
//!     without telling anything; a late wake-up that costs a period is
//!     counted by `missed_periods`, judged above;
//!   - a stale-sample or non-finite-input trip that still holds (the
//!     plant is in the safe state as the summary is taken), or any that
//!     recovered: the plant spent time in the safe state. When an external
//!     robot's stale samples degrade the run, or its stale-sample trips
//!     recovered twice or more, and no rate is declared, the verdict adds
//!     the rate measured and the key to declare it (`samples arrive at
//!     50.0 Hz and no state rate is declared: set plant.state_rate = 50`);
//!   - any unconverged plan adopted: the fast loop followed a plan short of
//!     the KKT tolerance;
//!   - any dropped report or record error: the summary's statistics or the
//!     `--record` file miss ticks.

use super::stats::Summary;
use super::trip_log::declare_hint;
use crate::control::TripCause;
use std::fmt;

/// Deadline misses tolerated, as a fraction of the intervals due.
pub const MAX_MISS_FRACTION: f64 = 0.01;
/// Skipped periods tolerated, as a fraction of the periods (run + skipped).
pub const MAX_SKIP_FRACTION: f64 = 0.01;
/// Stale samples tolerated, as a fraction of the ticks run.
pub const MAX_STALE_FRACTION: f64 = 0.01;
/// The 99th percentile of the wake-up latency tolerated, in ticks.
pub const MAX_LATENCY_TICKS: f64 = 0.5;

/// How a run went, with the reasons when it did not go well.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Every rule held.
    Healthy,
    /// Control went on, but some rule of the degraded kind was broken.
    Degraded(Vec<String>),
    /// The run did not control the plant to the end.
    Failed(Vec<String>),
}

impl Verdict {
    /// The verdict's word: `healthy`, `degraded` or `failed`.
    pub fn word(&self) -> &'static str {
        match self {
            Verdict::Healthy => "healthy",
            Verdict::Degraded(_) => "degraded",
            Verdict::Failed(_) => "failed",
        }
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Verdict::Healthy => f.write_str("healthy"),
            Verdict::Degraded(why) | Verdict::Failed(why) => {
                write!(f, "{}: {}", self.word(), why.join("; "))
            }
        }
    }
}

/// True when `count` is above `fraction` of `of` (never for a count of 0).
fn above(count: u64, of: u64, fraction: f64) -> bool {
    count > 0 && count as f64 > fraction * of as f64
}

/// The rules that fail a run, each with its reason.
fn failures(s: &Summary) -> Vec<String> {
    let mut why = Vec::new();
    if let Some(cause) = s.last_trip.filter(|c| c.is_fatal()) {
        why.push(format!("fatal trip {}", cause.name()));
    }
    if s.non_finite_inputs > 0 {
        why.push(format!("{} non-finite inputs", s.non_finite_inputs));
    }
    if every_solve_failed(s) {
        why.push(format!(
            "every solve failed ({} failures, no plan for any of the {} intervals due)",
            s.solver_failures, s.intervals_due
        ));
    }
    why
}

/// True when solves failed and no interval due got a plan, not even late:
/// the run never followed a plan, whatever else went well.
pub fn every_solve_failed(s: &Summary) -> bool {
    s.solver_failures > 0
        && s.intervals_due > 0
        && s.deadline_misses >= s.intervals_due
        && s.late_adoptions == 0
}

/// The rules that degrade a run, each with its reason.
fn degradations(s: &Summary) -> Vec<String> {
    let mut why = Vec::new();
    if above(s.deadline_misses, s.intervals_due, MAX_MISS_FRACTION) {
        why.push(format!(
            "deadline misses {}/{} intervals (> 1 %)",
            s.deadline_misses, s.intervals_due
        ));
    }
    let periods = s.cycles + s.missed_periods;
    if above(s.missed_periods, periods, MAX_SKIP_FRACTION) {
        why.push(format!(
            "missed periods {}/{periods} (> 1 %)",
            s.missed_periods
        ));
    }
    if above(s.stale_samples, s.cycles, MAX_STALE_FRACTION) {
        why.push(format!(
            "stale samples {}/{} ticks (> 1 %, each older than 3 state periods)",
            s.stale_samples, s.cycles
        ));
    }
    let latency_limit = MAX_LATENCY_TICKS * s.tick_period_us;
    if s.tick_period_us > 0.0 && s.loop_latency_p99_us > latency_limit {
        why.push(format!(
            "loop latency p99 {:.0} us > half a tick ({latency_limit:.0} us)",
            s.loop_latency_p99_us
        ));
    }
    // A recoverable trip that still holds is not one that recovered: the
    // plant is held (then at zero input) as this summary is taken.
    let holding = s.last_trip.filter(|c| !c.is_fatal()).zip(s.safe_since_s);
    if let Some((cause, since)) = holding {
        why.push(format!(
            "in the safe state since t = {since:.3} s ({})",
            cause.name()
        ));
    }
    let recovered = s.recovered_trips;
    if recovered > 0 {
        let trips = if recovered == 1 { "trip" } else { "trips" };
        // The cause named when the latest trip is one that recovered:
        // misses while the safe state held are counted apart
        // (`safe_state_misses`), and the trip is what they come from.
        match s.last_trip.filter(|c| !c.is_fatal() && holding.is_none()) {
            Some(cause) => why.push(format!(
                "{recovered} safety {trips} recovered (the last for {})",
                cause.name()
            )),
            None => why.push(format!("{recovered} safety {trips} recovered")),
        }
    }
    // States of a robot slower than the tick, its rate not declared, are
    // stale between two, and trip the safe state at each gap that outlasts
    // the sample age, then recover at the next state (a summary may fall in
    // the safe state between two): a steady rate, unlike a sensor that died
    // (its one trip holds).
    let stale = above(s.stale_samples, s.cycles, MAX_STALE_FRACTION);
    let repeating = recovered >= 2 && s.last_trip == Some(TripCause::StaleSample);
    if let Some(key) = s
        .rate_key
        .filter(|_| repeating || (stale && holding.is_none()))
        && let Some(hint) = declare_hint(key, s.state_rate_hz, 1e6 / s.tick_period_us)
    {
        why.push(hint);
    }
    if s.unconverged_plans > 0 {
        why.push(format!("{} unconverged plans adopted", s.unconverged_plans));
    }
    if s.dropped_reports > 0 {
        why.push(format!("{} dropped reports", s.dropped_reports));
    }
    if s.record_errors > 0 {
        why.push(format!("{} record errors", s.record_errors));
    }
    why
}

/// The verdict on `s`: failed if any failing rule broke (its reasons first,
/// then the degrading ones), else degraded if any degrading rule broke.
pub fn verdict(s: &Summary) -> Verdict {
    let mut failed = failures(s);
    let degraded = degradations(s);
    if !failed.is_empty() {
        failed.extend(degraded);
        Verdict::Failed(failed)
    } else if !degraded.is_empty() {
        Verdict::Degraded(degraded)
    } else {
        Verdict::Healthy
    }
}

#[cfg(test)]
mod tests;
