//! The supervisor: the daemon's main thread while the others run.
//!
//! It never touches the control path. The fast loop trips its own safe state
//! within a tick (stale or non-finite samples, non-finite inputs) and raises
//! a flag when the cause is fatal; the supervisor watches that flag, the
//! liveness of every thread, the duration and the stop signal, and says why
//! the run must end.

use super::clock;
use crate::control::TripCause;
use std::sync::atomic::{AtomicBool, Ordering};

/// How often the supervisor looks, ns.
const POLL_NS: u64 = 2_000_000;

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
}

impl Watch<'_> {
    /// Waits until the run must end; `alive` tells whether every thread is
    /// still running. The threads run until the supervisor halts them, so
    /// one that has ended before that died (it panicked).
    pub fn wait(&self, alive: impl Fn() -> bool) -> Ending {
        loop {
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
