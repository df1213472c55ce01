//! A commanded reference waits for its trial: the optimizer solves the plan
//! for the next boundary with it, from the robot's predicted state, and keeps
//! it only when that plan is usable and stays inside the envelope
//! (`rt::trial::Trial`). The command's reply is that verdict.

use super::Controls;
use crate::config::Config;
use crate::control::SafetyConfig;
use crate::rt::trial::Trial;
use crate::service::Reply;
use crossbeam_channel::Receiver;
use std::sync::atomic::Ordering;
use std::time::Duration;

impl Controls {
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
