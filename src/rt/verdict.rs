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
//!     fast loop regulated on states older than a tick;
//!   - the wake-up latency's 99th percentile above half a tick
//!     ([`MAX_LATENCY_TICKS`]): one input in a hundred written late by a
//!     sizeable part of its period, which the virtual-time design does not
//!     model. The largest latency is not judged: a kernel without
//!     PREEMPT_RT has outliers of milliseconds (an hour's soak on a 2-core
//!     VM: 41 ms at a 1 ms tick) that would mark every long run degraded
//!     without telling anything; a late wake-up that costs a period is
//!     counted by `missed_periods`, judged above;
//!   - any safety trip that recovered (a stale-sample or non-finite-input
//!     trip): the plant spent time in the safe state;
//!   - any unconverged plan adopted: the fast loop followed a plan short of
//!     the KKT tolerance;
//!   - any dropped report or record error: the summary's statistics or the
//!     `--record` file miss ticks.

use super::stats::Summary;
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
            "stale samples {}/{} ticks (> 1 %)",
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
    let fatal = s.last_trip.is_some_and(|c| c.is_fatal());
    // A fatal trip is counted among the trips; the others recovered.
    let recovered = s.safety_trips.saturating_sub(u64::from(fatal));
    if recovered > 0 {
        // The cause named: misses while the safe state held are counted
        // apart (`safe_state_misses`), and the trip is what they come from.
        match s.last_trip.filter(|c| !c.is_fatal()) {
            Some(cause) => why.push(format!(
                "{recovered} safety trips recovered (the last for {})",
                cause.name()
            )),
            None => why.push(format!("{recovered} safety trips recovered")),
        }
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
mod tests {
    use super::*;
    use crate::control::TripCause;

    /// A clean 10 s run at 1 kHz with h = 0.5 s.
    fn clean() -> Summary {
        Summary {
            cycles: 10_000,
            intervals_due: 20,
            tick_period_us: 1000.0,
            loop_latency_p99_us: 80.0,
            loop_latency_max_us: 40_000.0,
            ..Summary::default()
        }
    }

    fn degraded_by(s: Summary, word: &str) {
        match verdict(&s) {
            Verdict::Degraded(why) => assert!(why.iter().any(|w| w.contains(word)), "{why:?}"),
            v => panic!("{v} for {s:?}"),
        }
    }

    #[test]
    fn a_clean_run_is_healthy() {
        assert_eq!(verdict(&clean()), Verdict::Healthy);
        assert_eq!(verdict(&clean()).to_string(), "healthy");
        // An empty summary (nothing run yet) breaks no rule.
        assert_eq!(verdict(&Summary::default()), Verdict::Healthy);
    }

    #[test]
    fn a_run_where_every_solve_failed_has_failed() {
        let s = Summary {
            deadline_misses: 20,
            solver_failures: 21,
            ..clean()
        };
        assert_eq!(
            verdict(&s).to_string(),
            "failed: every solve failed (21 failures, no plan for any of the 20 intervals due); deadline misses 20/20 intervals (> 1 %)"
        );
        // One plan adopted, however late, is a run that followed a plan.
        let late = Summary {
            late_adoptions: 1,
            ..s
        };
        assert!(
            matches!(verdict(&late), Verdict::Degraded(_)),
            "{}",
            verdict(&late)
        );
        // Misses without failed solves (slow solves) only degrade.
        let slow = Summary {
            solver_failures: 0,
            ..s
        };
        assert!(
            matches!(verdict(&slow), Verdict::Degraded(_)),
            "{}",
            verdict(&slow)
        );
    }

    #[test]
    fn deadline_misses_above_one_percent_degrade() {
        let s = Summary {
            intervals_due: 200,
            deadline_misses: 2,
            ..clean()
        };
        assert_eq!(verdict(&s), Verdict::Healthy, "1 % is tolerated");
        degraded_by(
            Summary {
                deadline_misses: 3,
                ..s
            },
            "deadline misses 3/200",
        );
    }

    #[test]
    fn skipped_periods_above_one_percent_degrade() {
        // 1 % of the 10,000 ticks run plus the ones skipped.
        let s = Summary {
            missed_periods: 103,
            ..clean()
        };
        assert_eq!(
            verdict(&Summary {
                missed_periods: 101,
                ..s
            }),
            Verdict::Healthy
        );
        degraded_by(s, "missed periods 103/10103");
    }

    #[test]
    fn stale_samples_above_one_percent_degrade() {
        assert_eq!(
            verdict(&Summary {
                stale_samples: 100,
                ..clean()
            }),
            Verdict::Healthy
        );
        degraded_by(
            Summary {
                stale_samples: 101,
                ..clean()
            },
            "stale samples",
        );
    }

    #[test]
    fn latency_p99_above_half_a_tick_degrades() {
        // The largest latency (40 ms here) is not judged, the 99th percentile is.
        let s = Summary {
            loop_latency_p99_us: 500.0,
            ..clean()
        };
        assert_eq!(verdict(&s), Verdict::Healthy);
        degraded_by(
            Summary {
                loop_latency_p99_us: 501.0,
                ..s
            },
            "half a tick (500 us)",
        );
    }

    #[test]
    fn a_recovered_trip_degrades_and_a_fatal_one_fails() {
        degraded_by(
            Summary {
                safety_trips: 1,
                last_trip: Some(TripCause::StaleSample),
                ..clean()
            },
            "1 safety trips recovered (the last for stale_sample)",
        );
        for cause in [
            TripCause::StateOutOfEnvelope,
            TripCause::NonFiniteState,
            TripCause::DeadThread,
            TripCause::StalledThread,
        ] {
            let s = Summary {
                safety_trips: 1,
                last_trip: Some(cause),
                ..clean()
            };
            assert_eq!(
                verdict(&s).to_string(),
                format!("failed: fatal trip {}", cause.name())
            );
        }
        // A recovered trip before the fatal one is reported after it.
        let s = Summary {
            safety_trips: 2,
            last_trip: Some(TripCause::StateOutOfEnvelope),
            ..clean()
        };
        assert_eq!(
            verdict(&s).to_string(),
            "failed: fatal trip state_out_of_envelope; 1 safety trips recovered"
        );
    }

    #[test]
    fn a_non_finite_input_fails() {
        let s = Summary {
            non_finite_inputs: 1,
            ..clean()
        };
        assert_eq!(verdict(&s).word(), "failed");
    }

    #[test]
    fn unconverged_plans_dropped_reports_and_record_errors_degrade() {
        degraded_by(
            Summary {
                unconverged_plans: 1,
                ..clean()
            },
            "unconverged",
        );
        degraded_by(
            Summary {
                dropped_reports: 1,
                ..clean()
            },
            "dropped reports",
        );
        degraded_by(
            Summary {
                record_errors: 1,
                ..clean()
            },
            "record errors",
        );
    }
}
