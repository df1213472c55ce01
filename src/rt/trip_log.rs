//! What the reporter logs of the fast loop's safety trips and their
//! recoveries. A robot slower than the tick whose rate is not declared
//! trips the safe state at each gap between two of its states and recovers
//! at the next (50 times a second at 50 Hz): so the first trip and the first
//! recovery of each cause are logged in full, and after that at most one
//! line a second tells how many more came. Every trip is still counted in
//! the summary (`safety_trips`).
//!
//! `cli::log_limit` caps the lines of the crates rhcd runs on, by the
//! writer, and leaves rhcd's own out on purpose: a line left out there is
//! lost but for a count, while these lines carry the cause, the time the
//! safe state lasted and what to declare.

use super::handoff::ThreadStats;
use crate::control::{LoopStats, TripCause};

/// At most one line a second per cause and kind after the first, ns.
const REPEAT_EVERY_NS: u64 = 1_000_000_000;

/// A trip, or the recovery from one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Event {
    Trip,
    Recovery,
}

/// One cause's trips or recoveries: when the last line was written, how
/// many came since, and the samples and ticks counted then.
struct Kind {
    cause: TripCause,
    event: Event,
    told_ns: u64,
    more: u64,
    samples: u64,
    ticks: u64,
}

/// The trip lines' limiter.
pub struct TripLog {
    /// The key that declares the robot's state rate, when an external
    /// robot's is not declared (`plant.state_rate`, `ros2.state_rate`).
    rate_key: Option<&'static str>,
    /// The fast loop's ticks a second.
    tick_hz: f64,
    kinds: Vec<Kind>,
    /// The latest counters seen.
    fast: LoopStats,
    thread: ThreadStats,
}

impl TripLog {
    /// A log for a run at `tick_hz`; `rate_key` as [`TripLog::rate_key`].
    pub fn new(rate_key: Option<&'static str>, tick_hz: f64) -> Self {
        Self {
            rate_key,
            tick_hz,
            kinds: Vec::new(),
            fast: LoopStats::default(),
            thread: ThreadStats::default(),
        }
    }

    /// The key that declares the robot's state rate, when an external
    /// robot's is not declared.
    pub fn rate_key(&self) -> Option<&'static str> {
        self.rate_key
    }

    /// The fast loop's counters `fast` and `thread` arrived at `now_ns`:
    /// logs the trips and recoveries since the last ones.
    pub fn stats(&mut self, fast: &LoopStats, thread: &ThreadStats, now_ns: u64) {
        let (trips, recoveries) = (
            fast.safety_trips.saturating_sub(self.fast.safety_trips),
            fast.recoveries.saturating_sub(self.fast.recoveries),
        );
        (self.fast, self.thread) = (*fast, *thread);
        // Not cleared by a recovery: the cause of the trip that recovered.
        let Some(cause) = fast.last_trip else { return };
        if recoveries > 0 {
            self.event(cause, Event::Recovery, recoveries, now_ns);
        }
        if trips > 0 {
            self.event(cause, Event::Trip, trips, now_ns);
        }
    }

    /// Writes the counts of the lines a second old or more that are left
    /// out; of every one when `all` (the run's end).
    pub fn flush(&mut self, now_ns: u64, all: bool) {
        for i in 0..self.kinds.len() {
            let k = &self.kinds[i];
            if k.more > 0 && (all || now_ns >= k.told_ns + REPEAT_EVERY_NS) {
                self.repeat(i, now_ns);
            }
        }
    }

    fn event(&mut self, cause: TripCause, event: Event, n: u64, now_ns: u64) {
        let found = self
            .kinds
            .iter()
            .position(|k| k.cause == cause && k.event == event);
        let Some(i) = found else {
            self.kinds.push(Kind {
                cause,
                event,
                told_ns: now_ns,
                more: n - 1,
                samples: self.thread.new_samples,
                ticks: self.ticks(),
            });
            self.full(cause, event);
            return;
        };
        self.kinds[i].more += n;
        if now_ns >= self.kinds[i].told_ns + REPEAT_EVERY_NS {
            self.repeat(i, now_ns);
        }
    }

    /// The ticks so far, run and skipped.
    fn ticks(&self) -> u64 {
        self.fast.cycles + self.thread.missed_periods
    }

    /// How long the latest safe state left lasted, ms.
    fn recovered_after_ms(&self) -> f64 {
        self.fast.recovered_after_ticks as f64 / self.tick_hz * 1e3
    }

    fn full(&self, cause: TripCause, event: Event) {
        match event {
            Event::Trip => tracing::error!(
                cause = cause.name(),
                safety_trips = self.fast.safety_trips,
                "safety trip: {}",
                cause.explanation()
            ),
            Event::Recovery => tracing::warn!(
                cause = cause.name(),
                recovered_trips = self.fast.recoveries,
                "safety trip {} recovered after {:.0} ms: samples fresh again; the terminal law u = -K(x - r) holds until the next plan",
                cause.name(),
                self.recovered_after_ms()
            ),
        }
    }

    /// The line telling the `kinds[i]` left out since the last.
    fn repeat(&mut self, i: usize, now_ns: u64) {
        let (samples, ticks) = (self.thread.new_samples, self.ticks());
        let k = &mut self.kinds[i];
        let seconds = (now_ns - k.told_ns) as f64 / 1e9;
        let (more, cause, event) = (k.more, k.cause, k.event);
        let rate = rate_hz(samples - k.samples, ticks - k.ticks, self.tick_hz);
        (k.told_ns, k.more, k.samples, k.ticks) = (now_ns, 0, samples, ticks);
        match event {
            Event::Trip => {
                let hint = match (cause, self.rate_key, rate) {
                    (TripCause::StaleSample, Some(key), Some(hz)) => {
                        declare_hint(key, hz, self.tick_hz)
                    }
                    _ => None,
                };
                tracing::error!(
                    cause = cause.name(),
                    safety_trips = self.fast.safety_trips,
                    repeated = more,
                    "safety trip: {} {more} more times in the last {seconds:.1} s{}",
                    cause.name(),
                    hint.map_or(String::new(), |h| format!("; {h}"))
                );
            }
            Event::Recovery => tracing::warn!(
                cause = cause.name(),
                recovered_trips = self.fast.recoveries,
                repeated = more,
                "safety trip {} recovered {more} more times in the last {seconds:.1} s (the latest after {:.0} ms)",
                cause.name(),
                self.recovered_after_ms()
            ),
        }
    }
}

/// Samples a second, `samples` new ones in `ticks` ticks at `tick_hz`
/// (None over no tick).
fn rate_hz(samples: u64, ticks: u64, tick_hz: f64) -> Option<f64> {
    (ticks > 0).then(|| samples as f64 / ticks as f64 * tick_hz)
}

/// What to declare when states arrive at `hz`, slower than a third of the
/// tick rate `tick_hz` (the rate at which an undeclared robot's states go
/// stale between two), under `key`: None when they come faster, or not at all.
pub fn declare_hint(key: &str, hz: f64, tick_hz: f64) -> Option<String> {
    if !(hz > 0.0 && hz < tick_hz / 3.0) {
        return None;
    }
    // A whole number from 10 Hz on: what a robot's rate is declared as.
    let declared = if hz >= 10.0 {
        format!("{}", hz.round())
    } else {
        format!("{}", (hz * 10.0).round() / 10.0)
    };
    Some(format!(
        "samples arrive at {hz:.1} Hz and no state rate is declared: set {key} = {declared}"
    ))
}

#[cfg(test)]
mod tests {
    use super::declare_hint;

    #[test]
    fn a_rate_slower_than_a_third_of_the_tick_is_told_with_its_key() {
        assert_eq!(
            declare_hint("plant.state_rate", 49.96, 1000.0).as_deref(),
            Some(
                "samples arrive at 50.0 Hz and no state rate is declared: set plant.state_rate = 50"
            )
        );
        assert_eq!(
            declare_hint("ros2.state_rate", 2.46, 1000.0).as_deref(),
            Some(
                "samples arrive at 2.5 Hz and no state rate is declared: set ros2.state_rate = 2.5"
            )
        );
        // Every tick's, or one every other tick: not stale, nothing to declare.
        assert_eq!(declare_hint("plant.state_rate", 1000.0, 1000.0), None);
        assert_eq!(declare_hint("plant.state_rate", 500.0, 1000.0), None);
        assert_eq!(declare_hint("plant.state_rate", 0.0, 1000.0), None);
    }
}
