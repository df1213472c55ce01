//! The cold solve: a multi-start, first without bounds, then with them
//! ([`ColdStarts::All`]), or the tail policy within the bounds with the held
//! states after it ([`ColdStarts::Tail`]: when it ends short of a KKT point;
//! [`ColdStarts::TailAndHeld`]: always) and the other starts as a rescue.
//!
//! Without bounds: from the tail policy rolled out from x₀ (u = 0 without
//! one), from each other start policy, and (when the solver has a held
//! start) by multiple shooting from the states held at x₀
//! ([`super::gaps`]), keeping the cheapest. With bounds:
//! from that unbounded optimum (in closed loop with its feedback gains, and
//! open loop), from the tail policy clamped to U, and by multiple shooting
//! from the held states within the bounds, keeping the cheapest.
//!
//! Measured on 40 stored cases (tests/data/peer_nmpc*.json): multiple
//! shooting alone from the held states reaches every cart-pole optimum but
//! only half the unicycle's (its tail laws find the rest); with the other
//! starts it finds cheaper optima in five unicycle cases (26 % cheaper in
//! one, two below the peers' best). A bounded optimum is not always near the
//! unbounded one: a unicycle case ends at 1.22 × the peers' best from the
//! unbounded optimum, at it from the clamped law.

use super::guess::Guess;
use super::{ColdStarts, DdpSolver};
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

    /// Solves from each of `starts` within the problem's bounds (`bounded`)
    /// or without, keeping the cheapest in `self.best`; a start that fails
    /// is dropped. Returns the iterations taken and the last failure.
    #[allow(clippy::too_many_arguments)] // the solve's own arguments, and the best so far
    fn multi_start<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        x0: &SVector<f64, NX>,
        starts: impl Iterator<Item = Guess>,
        bounded: bool,
        out: &mut Solution<NX, NU>,
        best: &mut f64,
        stop: &dyn Fn() -> bool,
    ) -> (usize, Option<SolveError>)
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let bounds = p.bounds.as_ref().filter(|_| bounded);
        let (mut iterations, mut failure) = (0, None);
        for guess in starts {
            self.initial_guess(p, bounds, x0, guess, out);
            // A start that leads nowhere (no strict minimum along it) is
            // dropped; the solve fails only if every start does.
            match self.iterate(p, bounds, out, self.settings.max_iterations, stop) {
                Ok(taken) if out.is_finite() => {
                    iterations += taken;
                    self.keep_if_best(p, out, best);
                }
                Ok(_) => failure = Some(SolveError::NotFinite),
                Err(e) => failure = Some(e),
            }
        }
        (iterations, failure)
    }

    /// A cold solve (see the module's documentation): the cheapest result is
    /// left in `out` and its gains in the workspace.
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
        let mut best = f64::INFINITY;
        if let both @ (ColdStarts::Tail | ColdStarts::TailAndHeld) = self.settings.cold {
            let both = both == ColdStarts::TailAndHeld;
            let taken = self.tail_first(p, x0, out, &mut best, both, stop);
            // `out` is now the cheapest start's, not the last one measured.
            self.checked = None;
            return taken;
        }
        let starts = (0..self.starts.len()).map(Guess::Start);
        let unbounded = std::iter::once(Guess::Tail)
            .chain(starts)
            .chain(self.held.map(|_| Guess::Held));
        let (mut iterations, failure) =
            self.multi_start(p, x0, unbounded, false, out, &mut best, stop);
        if best == f64::INFINITY {
            return Err(failure.unwrap_or(SolveError::NotFinite));
        }
        if p.bounds.is_some() {
            out.copy_from(&self.best);
            self.previous.copy_from_slice(&out.u);
            self.previous_x.copy_from_slice(&out.x);
            self.previous_k.copy_from_slice(&self.best_k);
            self.previous_nu.copy_from(&out.nu);
            best = f64::INFINITY;
            let bounded = [Guess::Shifted(0), Guess::OpenLoop, Guess::Tail]
                .into_iter()
                .chain(self.held.map(|_| Guess::Held));
            let (taken, failure) = self.multi_start(p, x0, bounded, true, out, &mut best, stop);
            iterations += taken;
            if best == f64::INFINITY {
                return Err(failure.unwrap_or(SolveError::NotFinite));
            }
        }
        out.copy_from(&self.best);
        self.k_fb.copy_from_slice(&self.best_k);
        // `out` is now the cheapest start's, not the last one measured.
        self.checked = None;
        Ok(iterations)
    }

    /// True when the cheapest start so far ends at a KKT point within the
    /// bounds (its costates left in `out`).
    fn best_converged<D, C>(
        &self,
        p: &Problem<D, C, NX, NU>,
        out: &mut Solution<NX, NU>,
        best: f64,
    ) -> bool
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        best < f64::INFINITY && {
            out.copy_from(&self.best);
            out.fill_costates_and_kkt(p, p.bounds.as_ref()).max() <= self.settings.kkt_tolerance
        }
    }

    /// [`ColdStarts::Tail`] and [`ColdStarts::TailAndHeld`] (`both`): the
    /// tail policy within the bounds, then the held states (when `both`, or
    /// when the tail's result is no KKT point), the cheapest kept; the start
    /// policies only when neither succeeds at a KKT point.
    fn tail_first<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        x0: &SVector<f64, NX>,
        out: &mut Solution<NX, NU>,
        best: &mut f64,
        both: bool,
        stop: &dyn Fn() -> bool,
    ) -> Result<usize, SolveError>
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let tail = std::iter::once(Guess::Tail);
        let (mut iterations, mut failure) = self.multi_start(p, x0, tail, true, out, best, stop);
        let mut converged = !both && self.best_converged(p, out, *best);
        if !converged && !stop() {
            let held = self.held.map(|_| Guess::Held).into_iter();
            let (taken, failed) = self.multi_start(p, x0, held, true, out, best, stop);
            iterations += taken;
            failure = failure.or(failed);
            converged = self.best_converged(p, out, *best);
        }
        if !converged && !stop() {
            let rescue = (0..self.starts.len()).map(Guess::Start);
            let (taken, failed) = self.multi_start(p, x0, rescue, true, out, best, stop);
            iterations += taken;
            failure = failure.or(failed);
        }
        if *best == f64::INFINITY {
            return Err(failure.unwrap_or(SolveError::NotFinite));
        }
        out.copy_from(&self.best);
        self.k_fb.copy_from_slice(&self.best_k);
        Ok(iterations)
    }
}
