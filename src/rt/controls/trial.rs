//! A commanded reference waits for its trial: the optimizer solves the plan
//! for the next boundary with it, from the robot's predicted state, and keeps
//! it only when that plan is usable and stays inside the envelope
//! (`rt::trial::Trial`). The command's reply is that verdict.

use super::Controls;
use crate::config::Config;
use crate::control::tryout::TryReference;
use crate::control::{Reference, SafetyConfig};
use crate::rt::handoff::ReporterCommand;
use crate::rt::trial::Trial;
use crate::service::Command;
use crate::service::Reply;
use crossbeam_channel::Receiver;
use std::sync::atomic::Ordering;
use std::time::Duration;

/// How long a trial waits for the robot's state from the reporter.
const STATE_WAIT: Duration = Duration::from_millis(250);

impl Controls {
    /// Sets where new references are tried in full (none: not tried).
    pub fn set_tryout(&self, tryout: Option<Box<dyn TryReference>>) {
        *self.tryout.lock() = tryout;
    }

    /// Ok when every leg of `r` passes its trial under `safety`
    /// ([`crate::control::tryout`]), the first from the robot's newest
    /// state (from rest at the last waypoint before the robot has spoken);
    /// else the waypoint at fault (named as `cmd` names it) and why. Paused
    /// or not: a reference accepted while paused is followed on resume.
    pub(super) fn tried(
        &self,
        r: &Reference,
        safety: &SafetyConfig,
        cmd: &Command,
    ) -> Result<(), String> {
        let mut tryout = self.tryout.lock();
        let Some(tryout) = tryout.as_mut() else {
            return Ok(());
        };
        let from = self.robot_state();
        tryout
            .try_reference(r, from.as_deref(), safety)
            .map_err(|refused| {
                // No waypoint (a reload's `[reference]` without any): the
                // way to the origin from the robot's state failed.
                let Some(i) = refused.waypoint else {
                    return format!(
                        "reference without waypoints (the origin, from the robot's state): {}",
                        refused.why
                    );
                };
                let p = r.waypoints()[i];
                let name = match cmd {
                    Command::Setpoint { .. } => "point".to_string(),
                    Command::Waypoints { .. } => format!("waypoints[{i}]"),
                    _ => format!("reference.waypoints[{i}]"),
                };
                format!("{name} = [{}, {}]: {}", p.x, p.y, refused.why)
            })
    }

    /// The robot's newest measured state, from the reporter (None before
    /// the first tick, or when the reporter does not answer).
    fn robot_state(&self) -> Option<Vec<f64>> {
        if !self.running_threads.load(Ordering::Acquire) {
            return None;
        }
        let (tx, rx) = crossbeam_channel::bounded(1);
        self.reporter.try_send(ReporterCommand::Now(tx)).ok()?;
        rx.recv_timeout(STATE_WAIT).ok().flatten().map(|(x, _)| x)
    }

    /// The trial for a new reference under `safety`, and where its verdict
    /// comes; none while the daemon waits for its robot (nothing is solved
    /// yet: the reference is checked against the envelope alone).
    pub(super) fn trial(
        &self,
        safety: &SafetyConfig,
    ) -> (Option<Trial>, Option<Receiver<Result<(), String>>>) {
        if !self.running_threads.load(Ordering::Acquire) {
            return (None, None);
        }
        let (verdict, rx) = crossbeam_channel::bounded(0);
        let trial = Trial {
            envelope: *safety,
            verdict,
        };
        (Some(trial), Some(rx))
    }

    /// The reply once the optimizer has tried the reference sent with
    /// `verdict`: it looks at its queue at the next request (within one
    /// sampling period, or at once between two) and solves within the next.
    pub(super) fn await_trial(
        cfg: &Config,
        sent: Reply,
        verdict: Option<Receiver<Result<(), String>>>,
    ) -> Reply {
        let Some(rx) = verdict.filter(|_| sent.ok) else {
            return sent;
        };
        let wait = Duration::from_secs_f64(2.0 * cfg.grid.sampling_period + 1.0);
        match rx.recv_timeout(wait) {
            Ok(Ok(())) => sent,
            Ok(Err(why)) => Reply::error(format!("{why}; the reference in force stays")),
            Err(_) => Reply::error(
                "the optimizer did not try the reference in time; the reference in force stays",
            ),
        }
    }
}
