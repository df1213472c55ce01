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

/// A watchdog variable systemd's `sd_watchdog_enabled(3)` would refuse:
/// refused here too (no pings), and named in a warning, not taken as unset.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WatchdogEnvError {
    /// `WATCHDOG_USEC` is not a whole number of microseconds.
    #[error("WATCHDOG_USEC = {0:?} is not a whole number of microseconds: no watchdog pings")]
    Usec(String),
    /// `WATCHDOG_PID` is not a process id.
    #[error("WATCHDOG_PID = {0:?} is not a process id: no watchdog pings")]
    Pid(String),
}

/// `WATCHDOG_USEC` = `usec` for this process (`me`), read as systemd's
/// `sd_watchdog_enabled(3)` reads it: None when unset, or when
/// `WATCHDOG_PID` names another process (the watchdog is a parent's); an
/// error when either does not parse, which systemd's reader refuses too
/// (`-EINVAL`) rather than take a garbled PID for none and ping for it.
pub fn watchdog_usec(
    usec: Option<&str>,
    pid: Option<&str>,
    me: u32,
) -> Result<Option<u128>, WatchdogEnvError> {
    let Some(text) = usec else {
        return Ok(None);
    };
    let usec: u64 = text
        .parse()
        .map_err(|_| WatchdogEnvError::Usec(text.into()))?;
    let Some(text) = pid else {
        return Ok(Some(usec.into()));
    };
    let pid: u32 = text
        .parse()
        .ok()
        .filter(|&p| p > 0)
        .ok_or_else(|| WatchdogEnvError::Pid(text.into()))?;
    Ok((pid == me).then_some(usec.into()))
}

/// The variable `name` of the environment, lossily if it is not UTF-8 (so
/// that it fails to parse, and is named, rather than read as unset).
fn env(name: &str) -> Option<String> {
    std::env::var_os(name).map(|v| v.to_string_lossy().into_owned())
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
        let usec = match watchdog_usec(
            env("WATCHDOG_USEC").as_deref(),
            env("WATCHDOG_PID").as_deref(),
            std::process::id(),
        ) {
            Ok(usec) => usec.filter(|_| enabled),
            Err(e) => {
                if enabled {
                    tracing::warn!("{e}");
                }
                None
            }
        };
        Self {
            enabled,
            watchdog_every_ns: usec.and_then(watchdog_every_ns),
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

    /// As `sd_watchdog_enabled(3)` reads them (systemd's
    /// src/libsystemd/sd-daemon/sd-daemon.c): a PID that does not parse is
    /// an error, not "no PID"; another process's PID means the watchdog is
    /// not ours; without WATCHDOG_USEC the PID is not looked at.
    #[test]
    fn a_garbled_watchdog_pid_is_refused_by_name_not_taken_as_unset() {
        let me = 4242;
        assert_eq!(
            watchdog_usec(Some("100000"), Some("xyz"), me),
            Err(WatchdogEnvError::Pid("xyz".into()))
        );
        for pid in ["", "0", "-1", "4242x", "99999999999"] {
            assert!(
                watchdog_usec(Some("100000"), Some(pid), me).is_err(),
                "{pid:?}"
            );
        }
        assert_eq!(
            WatchdogEnvError::Pid("xyz".into()).to_string(),
            "WATCHDOG_PID = \"xyz\" is not a process id: no watchdog pings"
        );
        assert_eq!(
            watchdog_usec(Some("1e5"), None, me),
            Err(WatchdogEnvError::Usec("1e5".into()))
        );
        assert_eq!(
            watchdog_usec(Some("100000"), Some("4242"), me),
            Ok(Some(100_000))
        );
        assert_eq!(watchdog_usec(Some("100000"), Some("4243"), me), Ok(None));
        assert_eq!(watchdog_usec(Some("100000"), None, me), Ok(Some(100_000)));
        assert_eq!(watchdog_usec(None, Some("xyz"), me), Ok(None));
    }
}
