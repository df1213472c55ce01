//! The optimizer seen by the drivers: one object-safe trait.
//!
//! The concrete optimizer is generic over its model, discretization, cost and
//! solver; the drivers (simulator and daemon) only need to hand it requests
//! and get plans back, once per interval. So they hold a
//! `Box<dyn Planner<NX, NU> + Send>`: one virtual call per sampling period,
//! while the fast loop, which runs every tick, stays fully static.

use super::{LoopConfig, LoopState, Plan, Reference, Strategy};
use crate::ocp::{Kkt, SolveError, SolveReport};
use nalgebra::SVector;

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
    /// E d̂: the fast loop's estimate of the push on the states'
    /// derivatives (zero without an estimator), which the prediction and
    /// the plan take into account. It travels in the request, by the ring
    /// the request travels by, so no lock is shared for it.
    pub disturbance: SVector<f64, NX>,
}

/// Why the optimizer produced no plan.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum OptimizerError {
    /// The solver or the sweep failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// A cold solve was stopped at its deadline short of a KKT point.
    #[error(
        "a cold solve stopped at its deadline short of a KKT point (largest KKT residual {residual:.3e}): its iterate is no plan"
    )]
    StoppedCold {
        /// The largest KKT residual of the iterate.
        residual: f64,
    },
    /// A solve that ended short of a KKT point (a hard state bound it could
    /// not meet, say), along which the NE sweep found no strict minimum.
    #[error(
        "the solve ended short of a KKT point (largest KKT residual {residual:.3e} after {iterations} iterations), and no NE gains exist along it"
    )]
    NoGains {
        /// The largest KKT residual of the iterate.
        residual: f64,
        /// The solve's iterations.
        iterations: usize,
        /// What the sweep found.
        #[source]
        cause: SolveError,
    },
}

/// The map from a state to the model's output point (pₓ, ṗₓ, p_y, ṗ_y).
pub type OutputMap<const NX: usize> =
    Box<dyn Fn(&SVector<f64, NX>) -> nalgebra::Vector4<f64> + Send>;

/// Predicts, solves and sweeps: one plan per request.
pub trait Planner<const NX: usize, const NU: usize> {
    /// x̂(t_{k+1}): the nominal model driven from x(t_k) over one sampling
    /// period by the law the fast loop will apply (Algorithm 1, step c).
    fn predict(&self, req: &Request<NX>) -> SVector<f64, NX>;

    /// Produces the plan asked for by `req` into `out` (for interval k+1, or
    /// k when the strategy does not predict). `stop` is the deadline signal
    /// passed to the solver, which then returns its best iterate.
    fn plan(
        &mut self,
        req: &Request<NX>,
        out: &mut Plan<NX, NU>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, OptimizerError>;

    /// Solves the problem of `req`, the first request (at tick 0), before
    /// the run starts, and publishes nothing: the solver keeps its solution
    /// as the warm start of the same request when the fast loop makes it,
    /// unshifted, so that the daemon's first plan is a warm solve within its
    /// deadline rather than a cold one. The daemon calls it before tick 0
    /// counts.
    fn prime(
        &mut self,
        req: &Request<NX>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, OptimizerError>;

    /// Forgets the plan the last [`Planner::plan`] produced: it was not
    /// published (a trial refused it, or a re-solve came too late), so the
    /// fast loop never holds it and the prediction must not replay it.
    fn retract(&mut self);

    /// The tick at which the plan asked for by `req` starts.
    fn plan_start(&self, req: &Request<NX>) -> u64 {
        let k = if self.strategy().predicts() {
            req.k + 1
        } else {
            req.k
        };
        self.loop_config().grid.interval_start(k)
    }

    /// The reference the next plans track (each plan carries a copy).
    fn reference(&self) -> Reference;

    /// Plans solved from now on track `reference`.
    fn set_reference(&mut self, reference: Reference);

    /// The fast loop's parameters, which the prediction replays.
    fn loop_config(&self) -> &LoopConfig<NX, NU>;

    /// The strategy it plans for.
    fn strategy(&self) -> Strategy;

    /// Names of the model's state components (CSV headers).
    fn state_names(&self) -> [&'static str; NX];

    /// Names of the model's input components (CSV headers).
    fn input_names(&self) -> [&'static str; NU];

    /// The output point (pₓ, ṗₓ, p_y, ṗ_y) of the model's state `x`.
    fn output_point(&self, x: &SVector<f64, NX>) -> nalgebra::Vector4<f64>;

    /// [`Planner::output_point`] as a function of its own, for a thread
    /// that measures the tracking error without the planner (the daemon's
    /// reporter).
    fn output_map(&self) -> OutputMap<NX>;

    /// Why no plan could come to rest at a waypoint of `reference` (its
    /// state beyond a hard state bound), or None when every one can.
    fn refuses(&self, _reference: &Reference) -> Option<String> {
        None
    }

    /// A copy of this planner, its solver's warm start included, for
    /// trials solved off the timed threads (None: it cannot be copied).
    fn fork(&self) -> Option<Box<dyn Planner<NX, NU> + Send>> {
        None
    }

    /// Forgets the solver's warm start: the next solve is cold.
    fn forget(&mut self) {}

    /// The OCP cost of `plan`'s solution, its KKT residuals and its largest
    /// state bound violation, measured afresh (costates recomputed)
    /// whatever the solver reported.
    fn evaluate(&self, plan: &Plan<NX, NU>) -> Evaluation;
}

/// A plan measured afresh ([`Planner::evaluate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    /// J, with the constraints' penalty (zero on hard ones at a KKT
    /// point, the L1 penalty of violated soft ones).
    pub cost: f64,
    /// The KKT residuals.
    pub kkt: Kkt,
    /// The largest violation of a state bound at x₁ … x_N, in the state's
    /// units (zero without state bounds).
    pub state_violation: f64,
    /// The largest value g > 0 of a path or terminal constraint (zero
    /// without them).
    pub constraint_violation: f64,
}
