//! A reload that shrinks the envelope is checked against what runs now.

use super::Controls;
use crate::control::SafetyConfig;
use crate::rt::handoff::ReporterCommand;
use std::time::Duration;

/// How long a reload waits for the robot's state from the reporter: a
/// reload may run on the supervisor, which must not be held for long.
const NOW_WAIT: Duration = Duration::from_millis(250);

impl Controls {
    /// Whether a smaller envelope `safety` holds what runs now: the robot's
    /// newest state, the set point it regulates to and the `commanded`
    /// points still in force (the new file's waypoints were checked when it
    /// was validated). The state comes from the reporter, which has every
    /// tick's record: nothing is asked of the fast thread.
    pub(super) fn envelope_holds(
        &self,
        safety: &SafetyConfig,
        commanded: &[[f64; 2]],
    ) -> Result<(), String> {
        let (tx, rx) = crossbeam_channel::bounded(1);
        if self.reporter.try_send(ReporterCommand::Now(tx)).is_err() {
            return Err("the reporter is busy or stopped: the robot's state is not known".into());
        }
        let now = rx.recv_timeout(NOW_WAIT).map_err(|_| {
            "the reporter did not answer: the robot's state is not known".to_string()
        })?;
        let Some((state, set_point)) = now else {
            return self.points_hold(safety, commanded);
        };
        let norm = safety.envelope_norm(&state);
        if !safety.holds_setpoint(norm) {
            return Err(format!(
                "the robot's state (the norm of its positions and speeds {norm:.6}) is {}",
                safety.outside_margin()
            ));
        }
        let norm = (set_point[0].powi(2) + set_point[1].powi(2)).sqrt();
        if !safety.holds_setpoint(norm) {
            return Err(format!(
                "the active set point ({}, {}) is {}",
                set_point[0],
                set_point[1],
                safety.outside_margin()
            ));
        }
        self.points_hold(safety, commanded)
    }

    /// Whether every commanded point is inside `safety` by its margin.
    fn points_hold(&self, safety: &SafetyConfig, commanded: &[[f64; 2]]) -> Result<(), String> {
        match commanded
            .iter()
            .find(|p| !safety.holds_setpoint(p[0].hypot(p[1])))
        {
            Some(p) => Err(format!(
                "the commanded set point ({}, {}) is {}",
                p[0],
                p[1],
                safety.outside_margin()
            )),
            None => Ok(()),
        }
    }
}
