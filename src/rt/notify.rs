//! systemd's notify protocol (`sd_notify(3)`), from the supervisor and the
//! reporter, never the fast thread. Without `NOTIFY_SOCKET` every call is a
//! no-op.
//!
//! - `READY=1` once the first plan is adopted: every thread runs, samples
//!   arrive, and the controller follows a plan.
//! - `WATCHDOG=1` every half `WATCHDOG_USEC`, but only when, since the last
//!   one, the fast loop ticked, it found new samples, and it is not stopped
//!   (a trip): a liveness proof, not a timer. A hung or tripped controller
//!   stops the pings, and systemd acts on its own.
//! - `STATUS=` with the key counters at each summary (from the reporter).
//! - `STOPPING=1` when the run ends.

use super::fast_thread::Progress;
use sd_notify::NotifyState;
use std::sync::atomic::{AtomicU64, Ordering};

/// What the supervisor tells systemd, and when.
pub struct Notifier {
    /// `NOTIFY_SOCKET` is set.
    enabled: bool,
    /// Half of `WATCHDOG_USEC`, ns.
    watchdog_every_ns: Option<u64>,
    ready: bool,
    last_ping_ns: u64,
    /// (fast-loop tick, new samples) at the last ping.
    seen: (u64, u64),
}

impl Notifier {
    /// From the environment systemd sets.
    pub fn from_env(now_ns: u64) -> Self {
        let enabled = std::env::var_os("NOTIFY_SOCKET").is_some();
        Self {
            enabled,
            watchdog_every_ns: sd_notify::watchdog_enabled()
                .filter(|_| enabled)
                .map(|d| (d.as_nanos() / 2).max(1) as u64),
            ready: false,
            last_ping_ns: now_ns,
            seen: (0, 0),
        }
    }

    fn send(&self, state: &[NotifyState]) {
        if self.enabled {
            // Best effort: a service manager that went away is nothing to stop for.
            let _ = sd_notify::notify(state);
        }
    }

    /// One look of the supervisor at `now_ns`.
    pub fn look(&mut self, now_ns: u64, fast_beat: &AtomicU64, progress: &Progress) {
        if !self.enabled {
            return;
        }
        if !self.ready && progress.adoptions.load(Ordering::Relaxed) > 0 {
            self.ready = true;
            self.send(&[NotifyState::Ready]);
        }
        let Some(every) = self.watchdog_every_ns else {
            return;
        };
        if now_ns < self.last_ping_ns + every {
            return;
        }
        let now_seen = (
            fast_beat.load(Ordering::Relaxed),
            progress.new_samples.load(Ordering::Relaxed),
        );
        let alive = now_seen.0 > self.seen.0
            && now_seen.1 > self.seen.1
            && !progress.stopped.load(Ordering::Relaxed);
        if alive {
            self.seen = now_seen;
            self.last_ping_ns = now_ns;
            self.send(&[NotifyState::Watchdog]);
        }
    }

    /// `STOPPING=1`.
    pub fn stopping(&self) {
        self.send(&[NotifyState::Stopping]);
    }
}

/// `STATUS=` with `text` (the reporter, at each summary).
pub fn status(text: &str) {
    if std::env::var_os("NOTIFY_SOCKET").is_some() {
        let _ = sd_notify::notify(&[NotifyState::Status(text)]);
    }
}
