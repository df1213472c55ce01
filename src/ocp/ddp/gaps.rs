//! Multiple-shooting iterates (feasibility-driven DDP, as Mastalli et al.'s
//! FDDP): the state trajectory need not be a roll-out of its inputs. The
//! gaps fᵢ = F(xᵢ₋₁, uᵢ₋₁) − xᵢ enter the backward pass through the
//! value function's expansion at the gap-closed state, V_x + V_xx f, and the
//! forward pass closes them by the step length: a step α leaves (1 − α)f,
//! and a full step makes the iterate a roll-out again (the gaps zero).
//!
//! Why: a cold start whose states are held at x₀ needs no law of the model's
//! own. The first backward pass is a Riccati recursion on the model
//! linearized at x₀ that already sees the whole horizon's cost, so its first
//! roll-out is a time-varying feedback law around x₀ rather than an open-loop
//! guess that can roll the system into a poor basin.

use super::DdpSolver;
use crate::ocp::{Cost, Discretization, Problem, Solution};

/// The model of the cost change along a step α of a multiple-shooting
/// iterate: the expected decrease is α(d₁ + ½αd₂), with d₁ and d₂ made of
/// the backward pass's terms and, while gaps are open, theirs.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Expected {
    /// −Σ kᵢ·Q_u,ᵢ: the first-order decrease of the inputs' step.
    pub linear: f64,
    /// −Σ kᵢ·Q_uu,ᵢ kᵢ: its curvature.
    pub quadratic: f64,
}

impl<const NX: usize, const NU: usize> DdpSolver<NX, NU> {
    /// Measures the gaps of `sol` into the workspace; true when all are zero
    /// (a roll-out).
    pub(super) fn measure_gaps<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        sol: &Solution<NX, NU>,
    ) -> bool
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let mut closed = true;
        for i in 0..sol.steps() {
            let gap = p.dynamics.transition(&sol.x[i], &sol.u[i]) - sol.x[i + 1];
            closed &= gap.iter().all(|g| *g == 0.0);
            self.gaps[i + 1] = gap;
        }
        closed
    }

    /// The expected decrease of a step `alpha` of an iterate with open gaps,
    /// after the forward pass put the trial states into the candidate: the
    /// gaps' share is −Σ V_x·f + ½Σ f·V_xx f for a full step, corrected by
    /// how far the trial states moved (the gaps close where they are).
    pub(super) fn expected_with_gaps(
        &self,
        e: Expected,
        sol: &Solution<NX, NU>,
        alpha: f64,
    ) -> f64 {
        let (mut dg, mut dq, mut dv) = (0.0, 0.0, 0.0);
        for i in 1..=sol.steps() {
            let f = &self.gaps[i];
            let vf = self.v_xx[i] * f;
            dg -= self.v_x[i].dot(f);
            dq += f.dot(&vf);
            dv += vf.dot(&(self.candidate.x[i] - sol.x[i]));
        }
        let d1 = e.linear + dg + dv;
        let d2 = e.quadratic + dq - 2.0 * dv;
        alpha * (d1 + 0.5 * alpha * d2)
    }

    /// After a step `alpha` accepted from an iterate with open gaps: a full
    /// step closed them; a shorter one left (1 − α) of each.
    pub(super) fn shrink_gaps(&mut self, alpha: f64) {
        if alpha == 1.0 {
            self.feasible = true;
        } else {
            self.gaps.iter_mut().for_each(|g| *g *= 1.0 - alpha);
        }
    }
}
