//! The optimizer component: predict x(t_{k+1}), solve from it, sweep.

use super::law::{self, LoopConfig, LoopState, Mode};
use super::{Plan, Strategy};
use crate::model::{Model, rk4_step};
use crate::ne::sweep;
use crate::ocp::{Cost, Discretization, Problem, SolveError, SolveReport, Solver};
use nalgebra::SVector;
use std::sync::Arc;

/// The set point r(t) the controller regulates to, as a function of time; it
/// must be an equilibrium of the model with u = 0 (for the double integrator,
/// any position at rest), so that regulating x − r is the same problem.
pub type Target<const NX: usize> = Arc<dyn Fn(f64) -> SVector<f64, NX> + Send + Sync>;

/// What the fast loop hands the optimizer at the start of interval k.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Request<const NX: usize> {
    /// The interval index k.
    pub k: u64,
    /// The tick of t_k.
    pub tick: u64,
    /// The measured x(t_k).
    pub x: SVector<f64, NX>,
    /// The fast loop's state after its tick at t_k.
    pub state: LoopState<NX>,
}

/// Why the optimizer produced no plan.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum OptimizerError {
    /// The solver or the sweep failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// Plans kept for replaying the fast loop in the prediction: the plan in use at
/// t_k may be the latest one published or, after a late delivery, the one before.
const HISTORY: usize = 2;

/// Predicts, solves and sweeps; owns its solver and the nominal model.
pub struct Optimizer<M, D, C, S, const NX: usize, const NU: usize> {
    model: M,
    problem: Problem<D, C, NX, NU>,
    solver: S,
    law: LoopConfig<NX, NU>,
    tick_dt: f64,
    strategy: Strategy,
    target: Target<NX>,
    history: [Plan<NX, NU>; HISTORY],
    newest: usize,
}

impl<M, D, C, S, const NX: usize, const NU: usize> Optimizer<M, D, C, S, NX, NU>
where
    M: Model<NX, NU>,
    D: Discretization<NX, NU>,
    C: Cost<NX, NU>,
    S: Solver<D, C, NX, NU>,
{
    /// An optimizer for `problem` that predicts with `model`, replaying the
    /// fast loop's law `law` at ticks of `tick_dt` seconds.
    pub fn new(
        model: M,
        problem: Problem<D, C, NX, NU>,
        solver: S,
        law: LoopConfig<NX, NU>,
        tick_dt: f64,
        strategy: Strategy,
        target: Target<NX>,
    ) -> Self {
        let mut empty = Plan::new(problem.steps, problem.dynamics.dt());
        empty.seq = u64::MAX; // matches no published plan
        Self {
            model,
            solver,
            law,
            tick_dt,
            strategy,
            target,
            history: std::array::from_fn(|_| empty.clone()),
            newest: 0,
            problem,
        }
    }

    /// The fast loop's parameters it replays in the prediction.
    pub fn loop_config(&self) -> &LoopConfig<NX, NU> {
        &self.law
    }

    /// The nominal model it predicts with.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The problem it solves.
    pub fn problem(&self) -> &Problem<D, C, NX, NU> {
        &self.problem
    }

    /// x̂(t_{k+1}): the nominal model driven from x(t_k) over one sampling
    /// period by the same law the fast loop will apply (Algorithm 1, step c).
    pub fn predict(&self, req: &Request<NX>) -> SVector<f64, NX> {
        let mut state = req.state;
        let plan = match state.mode {
            Mode::Plan => self.history.iter().find(|p| p.seq == state.plan_seq),
            _ => None,
        };
        let plan = match plan {
            Some(p) => p,
            None => {
                // A plan we no longer hold: predict with the terminal law.
                if state.mode == Mode::Plan {
                    state.mode = Mode::Fallback;
                }
                &self.history[self.newest]
            }
        };
        let mut x = req.x;
        for tick in req.tick..self.plan_start(req) {
            let u = law::input(&self.law, &mut state, plan, tick, &x);
            let t = tick as f64 * self.tick_dt;
            x = rk4_step(|_, x| self.model.f(x, &u), t, &x, self.tick_dt);
        }
        x
    }

    /// The tick t_{k+1} at which the plan asked for by `req` starts.
    fn plan_start(&self, req: &Request<NX>) -> u64 {
        (req.k + 1) * self.law.ticks_per_interval
    }

    /// Produces the plan for interval k+1 (or k, for `ideal`) into `out`.
    ///
    /// The OCP is solved in coordinates relative to the set point r(t_{k+1});
    /// x* is stored back in absolute coordinates. `stop` is the deadline
    /// signal passed to the solver.
    pub fn plan(
        &mut self,
        req: &Request<NX>,
        out: &mut Plan<NX, NU>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, OptimizerError> {
        let (seq, start, x0) = if self.strategy.predicts() {
            (req.k + 1, self.plan_start(req), self.predict(req))
        } else {
            (req.k, req.tick, req.x)
        };
        let target = (self.target)(start as f64 * self.tick_dt);
        let report = self
            .solver
            .solve(&self.problem, &(x0 - target), &mut out.solution, stop)?;
        sweep(&self.problem, &out.solution, &mut out.gains)?;
        for x in out.solution.x.iter_mut() {
            *x += target;
        }
        let sol = &out.solution;
        for (i, t) in out.tangents.iter_mut().enumerate() {
            *t = [
                self.model.f(&sol.x[i], &sol.u[i]),
                self.model.f(&sol.x[i + 1], &sol.u[i]),
            ];
        }
        out.seq = seq;
        out.start_tick = start;
        out.x_pred = x0;
        out.target = target;
        self.newest = (self.newest + 1) % HISTORY;
        self.history[self.newest].copy_from(out);
        Ok(report)
    }
}
