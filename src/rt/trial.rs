//! The trial a commanded reference must pass before it is accepted: the
//! plan solved with it for the next boundary, from the state the robot is
//! predicted to have there. A set point the solver cannot plan for from
//! where the robot is (a solve that fails, a plan with a non-finite number
//! or an input outside U), or one whose planned path leaves the envelope, is
//! refused and the reference in force stays: accepting it would leave the
//! robot under the old reference or the terminal law while every later
//! solve fails.

use crate::control::{Plan, SafetyConfig, ladder};
use crate::ocp::InputBounds;
use crossbeam_channel::Sender;
use std::time::Duration;

/// What a reference change must pass, and where its verdict goes.
#[derive(Clone, Debug)]
pub struct Trial {
    /// The envelope the planned path must stay inside (the one in force,
    /// or a reload's new one).
    pub envelope: SafetyConfig,
    /// Ok, or why the reference is refused. A zero-capacity channel: the
    /// optimizer keeps the reference only when the asker took the verdict.
    pub verdict: Sender<Result<(), String>>,
}

/// How long the optimizer offers a verdict to its asker, who waits for it
/// unless it has given up (then the offer fails at once).
const OFFER: Duration = Duration::from_millis(5);

impl Trial {
    /// Ok when `solved` produced `plan`, valid under `bounds`, whose
    /// planned states stay inside the envelope by its margin; else why not.
    pub fn judge<const NX: usize, const NU: usize>(
        &self,
        solved: &Result<(), String>,
        plan: &Plan<NX, NU>,
        bounds: Option<&InputBounds<NU>>,
    ) -> Result<(), String> {
        if let Err(e) = solved {
            return Err(format!(
                "the trial solve from the robot's predicted state at the next boundary failed ({e})"
            ));
        }
        if !ladder::valid(plan, bounds) {
            return Err(
                "the trial plan is not usable (a non-finite number, or an input outside U)".into(),
            );
        }
        let safety = &self.envelope;
        let peak = plan
            .solution
            .x
            .iter()
            .map(|x| safety.envelope_norm(x.as_slice()))
            .fold(0.0, f64::max);
        if !safety.holds_setpoint(peak) {
            return Err(format!(
                "the trial plan takes the robot's positions and speeds to a norm of {peak:.1}, {}",
                safety.outside_margin()
            ));
        }
        Ok(())
    }

    /// Hands `verdict` to the asker; Err when it has given up waiting (the
    /// reference must then not be kept: it was told nothing was changed).
    pub fn tell(&self, verdict: Result<(), String>) -> Result<(), String> {
        match self.verdict.send_timeout(verdict.clone(), OFFER) {
            Ok(()) => verdict,
            Err(_) => Err("the asker gave up waiting for the trial".into()),
        }
    }
}
