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
//! a multi-start ([`cold`]), and every solve ends with the KKT residuals
//! of its result, which decide whether it converged.
//!
//! One file per concern: the solver, its workspace and its warm start here;
//! the Newton iteration ([`newton`]: backward pass, forward roll-outs, line
//! search); where an initial trajectory comes from ([`guess`]); the cold
//! multi-start ([`cold`]).

mod cold;
mod gaps;
mod guess;
mod lagrangian;
mod newton;

use super::{
    Cost, Discretization, Kkt, Multipliers, Problem, Solution, SolveError, SolveReport, Solver,
};
use guess::Guess;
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
    /// Newton steps with the dynamics' curvature left out (iLQR, a
    /// Gauss-Newton method): cheaper per iteration, and a descent direction
    /// where large costates make the exact Hessian indefinite. The optimum
    /// is the same; the NE sweep always uses the exact Hessian.
    pub gauss_newton: bool,
    /// Keep iterating past the expected-decrease test until the KKT
    /// residuals are met (or only round-off is left).
    pub refine: bool,
    /// Where a cold solve starts (see [`ColdStarts`]).
    pub cold: ColdStarts,
}

/// Where a cold solve starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColdStarts {
    /// Every start, first without the bounds and then within them, the
    /// cheapest kept: the unicycle's, whose own laws find optima the held
    /// states miss (see `cold`).
    #[default]
    All,
    /// The tail policy rolled out from x₀ within the bounds; every state
    /// held at x₀ (multiple shooting) only when it does not end at a KKT
    /// point, the cheaper kept; each start policy only when neither does.
    /// Measured with the bounds on: from the cart-pole's acados x₀ and its
    /// five stored swing-ups within half a turn of upright the tail law
    /// alone reached the peers' best in all six (14 to 29 iterations), the
    /// held states in four of five (2.15 times the best in one); on the
    /// drone's eight it reached the best in all (6 to 18).
    Tail,
    /// Both starts within the bounds every time, the cheaper kept: the tail
    /// policy and the held states; each start policy only when neither ends
    /// at a KKT point. For a model whose own law lands in a poorer optimum
    /// from some states: on the kinematic unicycle's 20 stored cases the
    /// tail law alone ended 8 to 17 % above the peers' best in three, the
    /// held states alone 2 and 11 % above in two; on 24 states of a
    /// kinematic bicycle, the tail law above in three (by 0.7, 2.2 and 58 %).
    TailAndHeld,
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
            gauss_newton: false,
            refine: false,
            cold: ColdStarts::All,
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
    previous_nu: Multipliers<NX>,
    has_previous: bool,
    /// The next warm start is not shifted (see `Solver::same_start_next`).
    unshifted: bool,
    tail: Option<TailPolicy<NX, NU>>,
    starts: Vec<TailPolicy<NX, NU>>,
    held: Option<SVector<f64, NU>>,
    feasible: bool,
    gaps: Vec<SVector<f64, NX>>,
    v_x: Vec<SVector<f64, NX>>,
    v_xx: Vec<SMatrix<f64, NX, NX>>,
    /// The KKT residuals of the iterate the last `iterate` left (with or
    /// without the bounds), its costates filled; None when not measured.
    checked: Option<(Kkt, bool)>,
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
            previous_nu: Multipliers::zeros(steps + 1),
            has_previous: false,
            unshifted: false,
            tail: None,
            starts: Vec::new(),
            held: None,
            feasible: true,
            gaps: vec![SVector::zeros(); steps + 1],
            v_x: vec![SVector::zeros(); steps + 1],
            v_xx: vec![SMatrix::zeros(); steps + 1],
            checked: None,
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

    /// Cold solves also start by multiple shooting from every state held at
    /// x₀ and every input at `u` (the equilibrium input of a model at rest):
    /// a start that needs no law of the model's own.
    pub fn with_held_start(mut self, u: SVector<f64, NU>) -> Self {
        self.held = Some(u);
        self
    }

    /// The settings, to change between solves.
    pub fn settings_mut(&mut self) -> &mut DdpSettings {
        &mut self.settings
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
        self.previous_nu.copy_from(&sol.nu);
        self.has_previous = true;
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
        self.finish(p, out, iterations, true)
    }

    /// Costates, KKT residuals, the warm start for the next solve; `cold`:
    /// the solve had no warm start.
    fn finish<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        out: &mut Solution<NX, NU>,
        iterations: usize,
        cold: bool,
    ) -> Result<SolveReport, SolveError>
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        if !out.is_finite() {
            return Err(SolveError::NotFinite);
        }
        // The iteration's own last test, when it measured this iterate
        // within the problem's bounds.
        let kkt = match self.checked.take() {
            Some((kkt, bounded)) if bounded == p.bounds.is_some() => kkt,
            _ => out.fill_costates_and_kkt(p, p.bounds.as_ref()),
        };
        self.previous.copy_from_slice(&out.u);
        self.previous_x.copy_from_slice(&out.x);
        self.previous_k.copy_from_slice(&self.k_fb);
        self.previous_nu.copy_from(&out.nu);
        self.has_previous = true;
        Ok(SolveReport {
            iterations,
            converged: kkt.max() <= self.settings.kkt_tolerance,
            kkt: Some(kkt),
            cold,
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
        let warm_shift = self.settings.warm_shift.filter(|_| self.has_previous);
        let warm_shift = warm_shift.map(|s| if self.unshifted { 0 } else { s });
        self.unshifted = false;
        let mut cold = true;
        let iterations = match warm_shift {
            Some(shift) => {
                self.initial_guess(p, p.bounds.as_ref(), x0, Guess::Shifted(shift), out);
                let warm = self.iterate(
                    p,
                    p.bounds.as_ref(),
                    out,
                    self.settings.max_iterations,
                    stop,
                );
                // The previous solution is left one sampling period staler by
                // every solve that fails, while each warm start shifts it by
                // one only: kept, it seeds a run of failures that grows with
                // the gap. It is dropped, and the solve starts again cold.
                match warm {
                    Ok(iterations) => {
                        cold = false;
                        iterations
                    }
                    Err(e) => {
                        self.has_previous = false;
                        if stop() {
                            return Err(e);
                        }
                        self.solve_cold(p, x0, out, stop)?
                    }
                }
            }
            None => self.solve_cold(p, x0, out, stop)?,
        };
        self.finish(p, out, iterations, cold)
    }

    fn same_start_next(&mut self) {
        self.unshifted = true;
    }

    fn forget(&mut self) {
        self.reset();
    }
}
