//! The supervisor: the daemon's main thread while the others run.
//!
//! It never touches the control path. The fast loop trips its own safe state
//! within a tick (stale or non-finite samples, non-finite inputs) and raises
//! a flag when the cause is fatal; the supervisor watches that flag, the
//! liveness of every thread, the duration and the stop signal, and says why
//! the run must end.

use crate::control::TripCause;
use crate::os::clock;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// How often the supervisor looks, ns.
const POLL_NS: u64 = 2_000_000;
/// A timed thread whose heartbeat has not moved for this long has stalled, ns.
const STALL_NS: u64 = 1_000_000_000;
/// A look later than this after the previous one means the supervisor itself
/// was held up (the process was stopped, the machine stalled): the
/// heartbeats' clocks restart instead of counting that time against them, ns.
const LATE_LOOK_NS: u64 = 100_000_000;

/// Why the run ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ending {
    /// A stop was asked for (a signal), or the duration has passed.
    Asked,
    /// A fatal safety trip of the fast loop (its cause is in its counters).
    FastLoopTrip,
    /// A fatal trip seen by the supervisor itself.
    Fatal(TripCause),
}

/// What the supervisor watches.
pub struct Watch<'a> {
    /// Set by a signal handler (or a test).
    pub stop: &'a AtomicBool,
    /// Set by the fast thread on a fatal trip (a non-finite state, or one
    /// out of the envelope).
    pub fatal: &'a AtomicBool,
    /// CLOCK_MONOTONIC time at which the duration ends, if any.
    pub end_ns: Option<u64>,
    /// Counters the timed threads (fast loop, plant) advance every tick.
    pub heartbeats: [&'a AtomicU64; 2],
    /// Called at every look with the time (systemd's notifications).
    pub on_look: &'a mut dyn FnMut(u64),
}

impl Watch<'_> {
    /// Waits until the run must end; `alive` tells whether every thread is
    /// still running. The threads run until the supervisor halts them, so
    /// one that has ended before that died (it panicked).
    pub fn wait(&mut self, alive: impl Fn() -> bool) -> Ending {
        let mut last_seen = self.heartbeats.map(|h| h.load(Ordering::Relaxed));
        let mut moved_at = [clock::now_ns(); 2];
        let mut looked = clock::now_ns();
        loop {
            let now = clock::now_ns();
            let late = now.saturating_sub(looked) > LATE_LOOK_NS;
            looked = now;
            (self.on_look)(now);
            for (i, h) in self.heartbeats.iter().enumerate() {
                let beat = h.load(Ordering::Relaxed);
                if beat != last_seen[i] || late {
                    (last_seen[i], moved_at[i]) = (beat, now);
                } else if now - moved_at[i] > STALL_NS {
                    return Ending::Fatal(TripCause::StalledThread);
                }
            }
            if self.fatal.load(Ordering::Acquire) {
                return Ending::FastLoopTrip;
            }
            if !alive() {
                return Ending::Fatal(TripCause::DeadThread);
            }
            if self.stop.load(Ordering::Relaxed)
                || self.end_ns.is_some_and(|e| clock::now_ns() >= e)
            {
                return Ending::Asked;
            }
            clock::sleep_ns(POLL_NS);
        }
    }
}
