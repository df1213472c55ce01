//! The supervisor: the daemon's main thread while the others run.
//!
//! It never touches the control path. The fast loop trips its own safe state
//! within a tick (stale or non-finite samples, non-finite inputs) and raises
//! a flag when the cause is fatal; the supervisor watches that flag, the
//! liveness of every thread, the duration and the stop signal, and says why
//! the run must end. It owns what it does between looks: systemd's
//! notifications and the reload a signal asks for.

use super::controls::Controls;
use super::handoff::{Progress, Shared};
use super::notify::Notifier;
use crate::control::TripCause;
use crate::os::clock;
use parking_lot::Mutex;
use std::sync::Arc;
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

/// The daemon's main thread while the components run.
pub struct Supervisor {
    /// Set by a signal handler, a `stop` command (or a test).
    stop: Arc<AtomicBool>,
    /// CLOCK_MONOTONIC time at which the duration ends, if any.
    end_ns: Option<u64>,
    /// Set by the fast thread on a fatal trip (a non-finite state, or one
    /// out of the envelope).
    fatal: Arc<AtomicBool>,
    /// Counters the timed threads (fast loop, plant or link) advance every tick.
    heartbeats: [Arc<AtomicU64>; 2],
    /// The fast loop's progress, for the notifier.
    progress: Arc<Progress>,
    /// What it tells systemd.
    notifier: Notifier,
    /// When set (SIGHUP), it reloads the config file and clears it.
    reload_now: Arc<AtomicBool>,
    /// Carries the reload out.
    controls: Arc<Controls>,
    /// The reload under way, if any.
    reloading: Option<std::thread::JoinHandle<crate::service::Reply>>,
    /// The threads stop.
    halt: Arc<AtomicBool>,
    /// Where it leaves a trip the fast loop cannot see, for the reporter.
    thread_trip: Arc<Mutex<Option<TripCause>>>,
}

impl Supervisor {
    /// A supervisor of the run whose flags are `shared`.
    pub fn new(
        shared: &Shared,
        stop: Arc<AtomicBool>,
        end_ns: Option<u64>,
        reload_now: Arc<AtomicBool>,
        controls: Arc<Controls>,
    ) -> Self {
        Self {
            stop,
            end_ns,
            fatal: shared.fatal.clone(),
            heartbeats: [shared.fast_beat.clone(), shared.plant_beat.clone()],
            progress: shared.progress.clone(),
            notifier: Notifier::from_env(clock::now_ns()),
            reload_now,
            controls,
            reloading: None,
            halt: shared.halt.clone(),
            thread_trip: shared.thread_trip.clone(),
        }
    }

    /// What it does at every look, at `now`. A reload runs on a thread of
    /// its own: a new reference in it waits for the optimizer's trial (up
    /// to two sampling periods), which the supervisor's looks must not.
    /// One at a time: a signal during a reload is taken after it.
    fn look(&mut self, now: u64) {
        self.notifier.look(now, &self.heartbeats[0], &self.progress);
        if self.reloading.as_ref().is_some_and(|r| r.is_finished()) {
            let _ = self.reloading.take().map(std::thread::JoinHandle::join);
        }
        if self.reloading.is_none() && self.reload_now.swap(false, Ordering::AcqRel) {
            let controls = self.controls.clone();
            let spawned = std::thread::Builder::new()
                .name("rhcd-reload".into())
                .spawn(move || controls.reload());
            match spawned {
                Ok(handle) => self.reloading = Some(handle),
                Err(e) => {
                    tracing::warn!(error = %e, "reload: no thread for it; reloading here");
                    self.controls.reload();
                }
            }
        }
    }

    /// Waits until the run must end; `alive` tells whether every vital
    /// thread is still running. The threads run until the supervisor halts
    /// them, so one that has ended before that died (it panicked).
    pub fn wait(&mut self, alive: impl Fn() -> bool) -> Ending {
        let mut last_seen = self
            .heartbeats
            .each_ref()
            .map(|h| h.load(Ordering::Relaxed));
        let mut moved_at = [clock::now_ns(); 2];
        let mut looked = clock::now_ns();
        loop {
            let now = clock::now_ns();
            let late = now.saturating_sub(looked) > LATE_LOOK_NS;
            looked = now;
            self.look(now);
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

    /// Ends the run for `ending`: leaves a trip it saw for the reporter,
    /// tells systemd, and halts the threads.
    pub fn halt(&self, ending: Ending) {
        if let Ending::Fatal(cause) = ending {
            *self.thread_trip.lock() = Some(cause);
        }
        self.notifier.stopping();
        self.halt.store(true, Ordering::Relaxed);
    }
}
