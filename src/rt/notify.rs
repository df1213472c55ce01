//! systemd's notify protocol (`sd_notify(3)`), from the supervisor and the
//! reporter, never the fast thread. Without `NOTIFY_SOCKET` every call is a
//! no-op.
//!
//! - `READY=1` once the first plan is adopted: every thread runs, samples
//!   arrive, and the controller follows a plan; with a first `STATUS=`, so
//!   that `systemctl status` says so before the first summary.
//! - `WATCHDOG=1` every half `WATCHDOG_USEC` (0, or 2⁶⁴ − 1, is systemd's
//!   "disabled": no pings), but only when, since the last
//!   one, the fast loop ticked, it found new samples, and it is not stopped
//!   (a trip): a liveness proof, not a timer. A hung or tripped controller
//!   stops the pings, and systemd acts on its own.
//! - `STATUS=` with the key counters at each summary (from the reporter).
//! - `RELOADING=1` with `MONOTONIC_USEC` when a reload starts, `READY=1`
//!   when it is over (`Type=notify-reload`).
//! - `STOPPING=1` when the run ends.

use super::handoff::Progress;
use sd_notify::NotifyState;
use std::sync::atomic::{AtomicU64, Ordering};

/// The status sent with the first `READY=1`.
pub const READY_STATUS: &str = "ready: following a plan; the first summary follows";

/// Half the watchdog period of `WATCHDOG_USEC` = `usec`, ns: None for 0 and
/// for 2⁶⁴ − 1 (systemd's "infinity"), which mean no watchdog, and for a
/// period whose half does not fit in u64 nanoseconds.
pub fn watchdog_every_ns(usec: u128) -> Option<u64> {
    if usec == 0 || usec >= u128::from(u64::MAX) {
        return None;
    }
    u64::try_from(usec * 1_000 / 2).ok().map(|ns| ns.max(1))
}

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
                .and_then(|d| watchdog_every_ns(d.as_micros())),
            ready: false,
            last_ping_ns: now_ns,
            seen: (0, 0),
        }
    }

    fn send(&self, state: &[NotifyState]) {
        if self.enabled {
            send_now(state);
        }
    }

    /// One look of the supervisor at `now_ns`.
    pub fn look(&mut self, now_ns: u64, fast_beat: &AtomicU64, progress: &Progress) {
        if !self.enabled {
            return;
        }
        if !self.ready && progress.adoptions.load(Ordering::Relaxed) > 0 {
            self.ready = true;
            self.send(&[NotifyState::Ready, NotifyState::Status(READY_STATUS)]);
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

/// Sends `state` to `NOTIFY_SOCKET` (if set) without ever waiting. Best
/// effort: a service manager that went away, or does not read (its queue,
/// 10 datagrams by default, is full), loses the message, never the
/// reporter's or the supervisor's time (`sd_notify::notify` sends
/// blocking, and a full queue held the reporter for good).
fn send_now(state: &[NotifyState]) {
    use std::os::linux::net::SocketAddrExt;
    use std::os::unix::ffi::OsStrExt;
    use std::os::unix::net::{SocketAddr, UnixDatagram};
    let Some(path) = std::env::var_os("NOTIFY_SOCKET") else {
        return;
    };
    let msg: String = state.iter().map(|s| format!("{s}\n")).collect();
    let Ok(sock) = UnixDatagram::unbound() else {
        return;
    };
    if sock.set_nonblocking(true).is_err() {
        return;
    }
    let _ = match path.as_bytes().strip_prefix(b"@") {
        Some(name) => SocketAddr::from_abstract_name(name)
            .and_then(|addr| sock.send_to_addr(msg.as_bytes(), &addr)),
        None => sock.send_to(msg.as_bytes(), &path),
    };
}

/// `STATUS=` with `text` (the reporter, at each summary).
pub fn status(text: &str) {
    send_now(&[NotifyState::Status(text)]);
}

/// `RELOADING=1` with `MONOTONIC_USEC` (systemd's `Type=notify-reload`),
/// when a reload starts.
pub fn reloading() {
    if let Ok(now) = NotifyState::monotonic_usec_now() {
        send_now(&[NotifyState::Reloading, now]);
    }
}

/// `READY=1` again when a reload is over (applied or refused).
pub fn reloaded() {
    send_now(&[NotifyState::Ready]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_disabled_watchdog_pings_never() {
        assert_eq!(watchdog_every_ns(0), None);
        assert_eq!(watchdog_every_ns(u128::from(u64::MAX)), None);
        assert_eq!(watchdog_every_ns(2_000_000), Some(1_000_000_000));
        assert_eq!(watchdog_every_ns(1), Some(500));
    }
}
