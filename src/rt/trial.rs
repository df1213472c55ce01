//! The trial a commanded reference must pass before it is accepted: the
//! plan solved with it for the next boundary, from the state the robot is
//! predicted to have there. A set point the solver cannot plan for from
//! where the robot is (a solve that fails or stops short of a KKT point, a
//! plan with a non-finite number or an input outside U), or one whose
//! planned path leaves the envelope, is
//! refused and the reference in force stays: accepting it would leave the
//! robot under the old reference or the terminal law while every later
//! solve fails.

use crate::control::{Plan, SafetyConfig, tryout};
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
        tryout::judge(&self.envelope, solved, plan, bounds)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Envelope, Grid};
    use crate::ocp::Kkt;

    fn trial(max_state: f64) -> Trial {
        let (verdict, _) = crossbeam_channel::bounded(0);
        let envelope = SafetyConfig {
            max_sample_age: 20,
            stale_ticks: 3,
            hold_ticks: 0,
            recovery_ticks: 10,
            max_state,
            envelope: Envelope::ALL,
        };
        Trial { envelope, verdict }
    }

    /// A zero plan of 10 steps, converged, whose first planned state is `x0`.
    fn plan(x0: [f64; 2]) -> Plan<2, 1> {
        let grid = Grid {
            tick_period: 0.001,
            grid_step: 0.01,
            sampling_period: 0.05,
            horizon: 0.1,
            ticks_per_step: 10,
            ticks_per_interval: 50,
            steps: 10,
        };
        let mut plan = Plan::new(&grid);
        plan.solution.x[0] = x0.into();
        plan.report.converged = true;
        plan
    }

    #[test]
    fn a_converged_plan_inside_the_envelope_passes() {
        assert_eq!(trial(10.0).judge(&Ok(()), &plan([3.0, 4.0]), None), Ok(()));
    }

    #[test]
    fn a_failed_solve_an_unconverged_plan_and_a_path_near_the_edge_are_refused() {
        let t = trial(10.0);
        let failed = t.judge(&Err("no strict minimum".into()), &plan([0.0; 2]), None);
        assert!(failed.unwrap_err().contains("failed (no strict minimum)"));
        let mut short = plan([0.0; 2]);
        short.report.converged = false;
        short.report.iterations = 40;
        short.report.kkt = Some(Kkt {
            stationarity: 5.46e5,
            defect: 0.0,
            ..Kkt::default()
        });
        let e = t.judge(&Ok(()), &short, None).unwrap_err();
        assert!(
            e.contains("did not converge (KKT residual 5.460e5 after 40 iterations)"),
            "{e}"
        );
        // A norm of 9.5 is inside max_state = 10, not inside its 10 % margin.
        let e = t.judge(&Ok(()), &plan([9.5, 0.0]), None).unwrap_err();
        assert!(e.contains("to a norm of 9.5"), "{e}");
        let mut nan = plan([0.0; 2]);
        nan.solution.u[3][0] = f64::NAN;
        assert!(
            t.judge(&Ok(()), &nan, None)
                .unwrap_err()
                .contains("not usable")
        );
    }
}
