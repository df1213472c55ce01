//! Where a solve's initial trajectory comes from: the previous plan shifted
//! (a warm start), its inputs open loop, or a start policy rolled out from x₀.

use super::DdpSolver;
use crate::ocp::{Cost, Discretization, InputBounds, Problem, Solution};
use nalgebra::SVector;

/// Where an initial guess comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Guess {
    /// The previous solution shifted by `shift` steps, in closed loop with
    /// its own feedback gains, its last steps from the tail policy.
    Shifted(usize),
    /// The stored previous solution's inputs, open loop (no gains).
    OpenLoop,
    /// The tail policy (the terminal law) from x₀, or u = 0 without one.
    Tail,
    /// Another start policy (`starts[j]`) from x₀.
    Start(usize),
    /// Multiple shooting: every state held at x₀, every input at the hold
    /// input (the gaps are closed by the iterations, see [`super::gaps`]).
    Held,
}

impl<const NX: usize, const NU: usize> DdpSolver<NX, NU> {
    /// Rolls the guess out from `x0` into `out`, inputs clamped to `bounds`.
    pub(super) fn initial_guess<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
        x0: &SVector<f64, NX>,
        guess: Guess,
        out: &mut Solution<NX, NU>,
    ) where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let n = p.steps;
        out.x[0] = *x0;
        // A warm start carries the previous plan's multipliers, shifted
        // with it; every other start begins without.
        match guess {
            _ if !p.has_multipliers() => {}
            Guess::Shifted(s) => out.nu.shifted_from(&self.previous_nu, s),
            _ => out.nu.clear(),
        }
        self.feasible = guess != Guess::Held;
        if guess == Guess::Held {
            let held = self.held.unwrap_or_else(SVector::zeros);
            let u = bounds.map_or(held, |bd| bd.clamp(&held));
            out.x.iter_mut().for_each(|x| *x = *x0);
            out.u.iter_mut().for_each(|v| *v = u);
            self.measure_gaps(p, out);
            return;
        }
        for i in 0..n {
            let tail = |x: &SVector<f64, NX>| match &self.tail {
                Some(tail) => tail(x),
                None => SVector::zeros(),
            };
            let u = match guess {
                Guess::Shifted(s) if i + s < n => {
                    self.previous[i + s]
                        + self.previous_k[i + s] * (out.x[i] - self.previous_x[i + s])
                }
                Guess::Shifted(_) if self.tail.is_none() => self.previous[n - 1],
                Guess::OpenLoop => self.previous[i],
                Guess::Start(j) => self.starts[j](&out.x[i]),
                Guess::Shifted(_) | Guess::Tail | Guess::Held => tail(&out.x[i]),
            };
            out.u[i] = bounds.map_or(u, |bd| bd.clamp(&u));
            out.x[i + 1] = p.dynamics.transition(&out.x[i], &out.u[i]);
        }
    }
}
