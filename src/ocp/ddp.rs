//! Differential dynamic programming with the full second-order backward pass
//! and box input constraints: the nonlinear OCP solver.
//!
//! Why DDP rather than multiple-shooting SQP: its backward pass at a converged
//! solution *is* the NE sweep (S = Vₓₓ, the λ-weighted curvature of F
//! included), its cost per iteration is O(N) with only small dense matrices —
//! static nalgebra types, no allocation after construction — and it warm
//! starts naturally from the shifted previous plan, so one or two iterations
//! per sampling period usually suffice. Box constraints are handled as in
//! box-DDP: each step's input QP is solved over the box, and the feedback rows
//! of clamped inputs are zero. Each iteration leaves a feasible trajectory, so
//! stopping at the deadline returns the best iterate so far. A cold solve is
//! a multi-start (`solve_cold`), and every solve ends with the KKT residuals
//! of its result, which decide whether it converged.

use super::box_qp;
use super::{
    Cost, Discretization, InputBounds, Kkt, Problem, Solution, SolveError, SolveReport, Solver,
};
use nalgebra::{SMatrix, SVector};
use std::fmt;
use std::sync::Arc;

/// Stopping rules and warm start of [`DdpSolver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DdpSettings {
    /// Iteration limit per solve.
    pub max_iterations: usize,
    /// Converged when the expected decrease is below `tolerance · (1 + J)`.
    pub tolerance: f64,
    /// Grid steps to shift the previous solution by when warm starting (the
    /// steps in one sampling period); `None`: a cold start every time.
    pub warm_shift: Option<usize>,
    /// A solve has converged when every KKT residual ([`Kkt`]) is at most this.
    pub kkt_tolerance: f64,
}

/// The KKT tolerance of the default settings: on ∂H/∂u, in cost per unit of
/// input (reached to 1e-7 at N = 500 on the unicycle).
pub const KKT_TOLERANCE: f64 = 1e-4;

impl Default for DdpSettings {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1e-12,
            warm_shift: None,
            kkt_tolerance: KKT_TOLERANCE,
        }
    }
}

/// The DDP solver and its preallocated workspace.
#[derive(Clone)]
pub struct DdpSolver<const NX: usize, const NU: usize> {
    settings: DdpSettings,
    k_ff: Vec<SVector<f64, NU>>,
    k_fb: Vec<SMatrix<f64, NU, NX>>,
    candidate: Solution<NX, NU>,
    best: Solution<NX, NU>,
    best_k: Vec<SMatrix<f64, NU, NX>>,
    previous: Vec<SVector<f64, NU>>,
    previous_x: Vec<SVector<f64, NX>>,
    previous_k: Vec<SMatrix<f64, NU, NX>>,
    has_previous: bool,
    tail: Option<TailPolicy<NX, NU>>,
    starts: Vec<TailPolicy<NX, NU>>,
}

/// A state-feedback law that extends a shifted warm start past the old
/// horizon (the terminal law, in the solver's coordinates): a far better tail
/// than holding the last input, so fewer iterations are needed.
pub type TailPolicy<const NX: usize, const NU: usize> =
    Arc<dyn Fn(&SVector<f64, NX>) -> SVector<f64, NU> + Send + Sync>;

impl<const NX: usize, const NU: usize> fmt::Debug for DdpSolver<NX, NU> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("DdpSolver")
            .field("settings", &self.settings)
            .field("has_previous", &self.has_previous)
            .field("tail", &self.tail.is_some())
            .finish()
    }
}

/// Line-search step sizes tried in turn.
const ALPHAS: [f64; 8] = [1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625, 0.0078125];

impl<const NX: usize, const NU: usize> DdpSolver<NX, NU> {
    /// A solver for problems of `steps` grid steps of `dt`.
    pub fn new(steps: usize, dt: f64, settings: DdpSettings) -> Self {
        Self {
            settings,
            k_ff: vec![SVector::zeros(); steps],
            k_fb: vec![SMatrix::zeros(); steps],
            candidate: Solution::zeros(steps, dt),
            best: Solution::zeros(steps, dt),
            best_k: vec![SMatrix::zeros(); steps],
            previous: vec![SVector::zeros(); steps],
            previous_x: vec![SVector::zeros(); steps + 1],
            previous_k: vec![SMatrix::zeros(); steps],
            has_previous: false,
            tail: None,
            starts: Vec::new(),
        }
    }

    /// Extends warm starts with `tail` instead of holding the last input.
    pub fn with_tail(mut self, tail: TailPolicy<NX, NU>) -> Self {
        self.tail = Some(tail);
        self
    }

    /// Cold solves also start from each of `starts` rolled out from x₀
    /// (besides the tail policy), keeping the cheapest.
    pub fn with_starts(mut self, starts: Vec<TailPolicy<NX, NU>>) -> Self {
        self.starts = starts;
        self
    }

    /// True when the next solve warm starts from the previous solution.
    pub fn is_warm(&self) -> bool {
        self.has_previous && self.settings.warm_shift.is_some()
    }

    /// Forgets the previous solution: the next solve starts cold.
    pub fn reset(&mut self) {
        self.has_previous = false;
    }

    /// Makes `sol` the previous solution the next solve warm starts from
    /// (open loop: no feedback gains along it).
    pub fn set_previous(&mut self, sol: &Solution<NX, NU>) {
        self.previous.copy_from_slice(&sol.u);
        self.previous_x.copy_from_slice(&sol.x);
        self.previous_k
            .iter_mut()
            .for_each(|k| *k = SMatrix::zeros());
        self.has_previous = true;
    }

    /// The backward pass along `sol` with regularization `mu`; returns the
    /// expected decrease of the cost, or None when a Quu is not positive definite.
    fn backward<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
        sol: &Solution<NX, NU>,
        mu: f64,
    ) -> Option<f64>
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let n = sol.steps();
        let mut v_x = p.cost.terminal_grad(&sol.x[n]);
        let mut v_xx = p.cost.terminal_hess(&sol.x[n]);
        let mut expected = 0.0;
        for i in (0..n).rev() {
            let (x, u) = (&sol.x[i], &sol.u[i]);
            let (a, b, curv) = p.dynamics.derivatives(x, u, &v_x);
            let (l_x, l_u, l2) = p.cost.stage_derivatives(x, u);
            let q_x = l_x + a.tr_mul(&v_x);
            let q_u = l_u + b.tr_mul(&v_x);
            let (va, vb) = (v_xx * a, v_xx * b);
            let q_xx = l2.xx + curv.xx + a.tr_mul(&va);
            let q_uu = l2.uu + curv.uu + b.tr_mul(&vb);
            let q_ux = l2.ux + curv.ux + b.tr_mul(&va);
            let q_uu_reg = q_uu + SMatrix::<f64, NU, NU>::identity() * mu;
            let (lo, hi) = match bounds {
                Some(bd) => (bd.lo - u, bd.hi - u),
                None => (
                    SVector::repeat(f64::NEG_INFINITY),
                    SVector::repeat(f64::INFINITY),
                ),
            };
            let qp = box_qp::solve(&q_uu_reg, &q_u, &lo, &hi)?;
            let mut qux_free = q_ux;
            for j in 0..NU {
                if !qp.free[j] {
                    qux_free.row_mut(j).fill(0.0);
                }
            }
            let k_fb = -(box_qp::masked(&q_uu_reg, &qp.free)
                .cholesky()?
                .solve(&qux_free));
            let k = qp.d;
            v_x = q_x + k_fb.tr_mul(&(q_uu * k)) + k_fb.tr_mul(&q_u) + q_ux.tr_mul(&k);
            let v = q_xx + k_fb.tr_mul(&(q_uu * k_fb)) + k_fb.tr_mul(&q_ux) + q_ux.tr_mul(&k_fb);
            v_xx = (v + v.transpose()) * 0.5;
            expected += k.dot(&q_u) + 0.5 * k.dot(&(q_uu * k));
            self.k_ff[i] = k;
            self.k_fb[i] = k_fb;
        }
        Some(-expected)
    }

    /// Rolls the policy u = clamp(ū + αk + K(x − x̄)) forward into the
    /// candidate; returns its cost.
    fn forward<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
        sol: &Solution<NX, NU>,
        alpha: f64,
    ) -> f64
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let c = &mut self.candidate;
        c.x[0] = sol.x[0];
        for i in 0..sol.steps() {
            let mut u = sol.u[i] + self.k_ff[i] * alpha + self.k_fb[i] * (c.x[i] - sol.x[i]);
            if let Some(bd) = bounds {
                u = bd.clamp(&u);
            }
            c.u[i] = u;
            c.x[i + 1] = p.dynamics.transition(&c.x[i], &u);
        }
        c.cost(p)
    }
}

/// Where an initial guess comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Guess {
    /// The previous solution shifted by `shift` steps, in closed loop with
    /// its own feedback gains, its last steps from the tail policy.
    Shifted(usize),
    /// The stored previous solution's inputs, open loop (no gains).
    OpenLoop,
    /// The tail policy (the terminal law) from x₀, or u = 0 without one.
    Tail,
    /// Another start policy (`starts[j]`) from x₀.
    Start(usize),
}

impl<const NX: usize, const NU: usize> DdpSolver<NX, NU> {
    /// Rolls the guess out from `x0` into `out`, inputs clamped to `bounds`.
    fn initial_guess<D, C>(
        &self,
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
                Guess::Shifted(_) | Guess::Tail => tail(&out.x[i]),
            };
            out.u[i] = bounds.map_or(u, |bd| bd.clamp(&u));
            out.x[i + 1] = p.dynamics.transition(&out.x[i], &out.u[i]);
        }
    }

    /// Newton iterations (backward pass, line search) from the trajectory in
    /// `out` until the expected decrease is below the tolerance, the
    /// iteration budget is spent or `stop`; returns the iterations taken.
    fn iterate<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
        out: &mut Solution<NX, NU>,
        budget: usize,
        stop: &dyn Fn() -> bool,
    ) -> Result<usize, SolveError>
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let mut cost = out.cost(p);
        let (mut mu, mut iterations) = (0.0, 0);
        while iterations < budget && !stop() {
            iterations += 1;
            let Some(expected) = self.backward(p, bounds, out, mu) else {
                mu = (mu * 10.0).max(1e-6);
                if mu > 1e8 {
                    return Err(SolveError::NotPositiveDefinite { step: 0 });
                }
                continue;
            };
            if expected <= self.settings.tolerance * (1.0 + cost.abs()) {
                break;
            }
            let accepted = ALPHAS.iter().find_map(|&alpha| {
                let c = self.forward(p, bounds, out, alpha);
                (c < cost - 1e-4 * alpha * expected).then_some((c, alpha))
            });
            match accepted {
                Some((c, alpha)) => {
                    // Swap buffers rather than copy: O(1), and nothing is allocated.
                    std::mem::swap(out, &mut self.candidate);
                    let decrease = cost - c;
                    cost = c;
                    mu = if mu > 1e-6 { mu / 10.0 } else { 0.0 };
                    // A full Newton step that moved the cost by less than
                    // √tolerance: stop if the KKT residuals are met (a third
                    // of a backward pass), rather than spend another backward
                    // pass to see the expected decrease vanish.
                    if alpha == 1.0
                        && decrease <= self.settings.tolerance.sqrt() * (1.0 + cost.abs())
                    {
                        out.fill_costates(p);
                        if out.kkt_within(p, bounds).max() <= self.settings.kkt_tolerance {
                            break;
                        }
                    }
                }
                None => {
                    // No decrease along this step: more regularization; at its
                    // limit the iterate is as good as this method gets.
                    mu = (mu * 10.0).max(1e-6);
                    if mu > 1e8 {
                        break;
                    }
                }
            }
        }
        Ok(iterations)
    }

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
    fn solve_cold<D, C>(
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

    /// Solves from the open-loop inputs `inputs` rolled out from `x0` (a
    /// guess from elsewhere: a coarser grid's solution, prolonged).
    pub fn solve_from<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        x0: &SVector<f64, NX>,
        inputs: &[SVector<f64, NU>],
        out: &mut Solution<NX, NU>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, SolveError>
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        out.dt = p.dynamics.dt();
        self.previous.copy_from_slice(inputs);
        self.initial_guess(p, p.bounds.as_ref(), x0, Guess::OpenLoop, out);
        let iterations = self.iterate(
            p,
            p.bounds.as_ref(),
            out,
            self.settings.max_iterations,
            stop,
        )?;
        self.finish(p, out, iterations)
    }

    /// Costates, KKT residuals, the warm start for the next solve.
    fn finish<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        out: &mut Solution<NX, NU>,
        iterations: usize,
    ) -> Result<SolveReport, SolveError>
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        out.fill_costates(p);
        if !out.is_finite() {
            return Err(SolveError::NotFinite);
        }
        let kkt: Kkt = out.kkt(p);
        self.previous.copy_from_slice(&out.u);
        self.previous_x.copy_from_slice(&out.x);
        self.previous_k.copy_from_slice(&self.k_fb);
        self.has_previous = true;
        Ok(SolveReport {
            iterations,
            converged: kkt.max() <= self.settings.kkt_tolerance,
            kkt: Some(kkt),
        })
    }
}

impl<D, C, const NX: usize, const NU: usize> Solver<D, C, NX, NU> for DdpSolver<NX, NU>
where
    D: Discretization<NX, NU>,
    C: Cost<NX, NU>,
{
    /// Warm (a previous solution and `warm_shift`): from the previous
    /// solution shifted by one sampling period and rolled out in closed loop
    /// with its own feedback gains, so that it follows the new x₀ to first
    /// order, its last steps from the tail policy. Cold: several starts, the
    /// cheapest kept (see `solve_cold`).
    fn solve(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        x0: &SVector<f64, NX>,
        out: &mut Solution<NX, NU>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, SolveError> {
        assert_eq!(
            out.steps(),
            p.steps,
            "the solution buffer has the problem's N"
        );
        out.dt = p.dynamics.dt();
        let iterations = match self.settings.warm_shift.filter(|_| self.has_previous) {
            Some(shift) => {
                self.initial_guess(p, p.bounds.as_ref(), x0, Guess::Shifted(shift), out);
                self.iterate(
                    p,
                    p.bounds.as_ref(),
                    out,
                    self.settings.max_iterations,
                    stop,
                )?
            }
            None => self.solve_cold(p, x0, out, stop)?,
        };
        self.finish(p, out, iterations)
    }
}
