//! The cold solve: a multi-start, first without bounds from every start
//! policy, then with the bounds from the best unbounded optimum.

use super::DdpSolver;
use super::guess::Guess;
use crate::ocp::{Cost, Discretization, Problem, Solution, SolveError};
use nalgebra::SVector;

impl<const NX: usize, const NU: usize> DdpSolver<NX, NU> {
    /// Keeps `out` (and the gains of its last backward pass) as the best
    /// candidate when it costs less than the best so far.
    fn keep_if_best<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        out: &Solution<NX, NU>,
        best: &mut f64,
    ) where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let cost = out.cost(p);
        if cost < *best {
            *best = cost;
            self.best.copy_from(out);
            self.best_k.copy_from_slice(&self.k_fb);
        }
    }
    /// A cold solve: from the terminal law rolled out from x₀ (u = 0 without
    /// a tail policy) and from each other start policy, first without
    /// bounds, keeping the cheapest; with bounds, then from that unbounded
    /// optimum twice — in closed loop with its feedback gains, and
    /// open loop — each clamped to U, keeping the cheaper. Single shooting
    /// from u = 0 rolls the robot away from the target into poor basins;
    /// the terminal law is near-optimal for it and costs one roll-out.
    pub(super) fn solve_cold<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        x0: &SVector<f64, NX>,
        out: &mut Solution<NX, NU>,
        stop: &dyn Fn() -> bool,
    ) -> Result<usize, SolveError>
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let budget = self.settings.max_iterations;
        let mut iterations = 0;
        let mut best = f64::INFINITY;
        let starts = (0..self.starts.len()).map(Guess::Start);
        let mut failure = None;
        for guess in std::iter::once(Guess::Tail).chain(starts) {
            self.initial_guess(p, None, x0, guess, out);
            // A start that leads nowhere (no strict minimum along it) is
            // dropped; the solve fails only if every start does.
            match self.iterate(p, None, out, budget, stop) {
                Ok(taken) if out.is_finite() => {
                    iterations += taken;
                    self.keep_if_best(p, out, &mut best);
                }
                Ok(_) => failure = Some(SolveError::NotFinite),
                Err(e) => failure = Some(e),
            }
        }
        if best == f64::INFINITY {
            return Err(failure.unwrap_or(SolveError::NotFinite));
        }
        out.copy_from(&self.best);
        self.k_fb.copy_from_slice(&self.best_k);
        let Some(bounds) = p.bounds.as_ref() else {
            return Ok(iterations);
        };
        self.previous.copy_from_slice(&out.u);
        self.previous_x.copy_from_slice(&out.x);
        self.previous_k.copy_from_slice(&self.k_fb);
        let mut best = f64::INFINITY;
        for guess in [Guess::Shifted(0), Guess::OpenLoop] {
            self.initial_guess(p, Some(bounds), x0, guess, out);
            iterations += self.iterate(p, Some(bounds), out, budget, stop)?;
            self.keep_if_best(p, out, &mut best);
        }
        out.copy_from(&self.best);
        self.k_fb.copy_from_slice(&self.best_k);
        Ok(iterations)
    }
}
