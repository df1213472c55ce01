//! The deterministic virtual-time driver.
//!
//! It runs the same components the daemon runs — plant, fast loop, optimizer —
//! on a tick counter instead of a clock. The optimizer's solve takes no virtual
//! time; its plan becomes available exactly at t_{k+1}, or `plan_delay_ticks`
//! later to exercise the deadline logic.

mod trace;

pub use trace::Trace;

use crate::control::{FastLoop, LoopStats, Optimizer, OptimizerError, Plan, Request, Strategy};
use crate::model::Model;
use crate::ocp::{Cost, Discretization, Solver};
use crate::plant::Plant;
use nalgebra::{SMatrix, SVector};
use std::collections::VecDeque;
use std::sync::Arc;

/// How to run a simulation.
#[derive(Clone)]
pub struct SimOptions<const NX: usize, const NU: usize> {
    /// The fast-loop period in seconds.
    pub tick_dt: f64,
    /// Number of ticks to run.
    pub duration_ticks: u64,
    /// Extra ticks between t_{k+1} and the plan's arrival.
    pub plan_delay_ticks: u64,
    /// The strategy (it decides when the optimizer is asked and for what).
    pub strategy: Strategy,
    /// For `ideal`: hold u = 0 on the first interval, as Algorithm 1 does.
    pub ideal_zero_first: bool,
    /// The closed-loop cost's integrand at (t, x, u).
    pub cost: ClosedLoopCost<NX, NU>,
}

/// The integrand of the closed-loop cost ∫ ℓ(t, x, u) dt a run is scored by
/// (for the paper: (x − r)ᵀQ(x − r) + uᵀRu).
pub type ClosedLoopCost<const NX: usize, const NU: usize> =
    Arc<dyn Fn(f64, &SVector<f64, NX>, &SVector<f64, NU>) -> f64 + Send + Sync>;

/// What a simulation produced.
#[derive(Clone, Debug)]
pub struct SimOutcome<const NX: usize, const NU: usize> {
    /// One row per tick.
    pub trace: Trace,
    /// ∫ xᵀQx + uᵀRu dt over the run (inputs held over each tick).
    pub cost: f64,
    /// The state after the last tick.
    pub final_state: SVector<f64, NX>,
    /// The fast loop's counters.
    pub stats: LoopStats,
    /// The largest disturbance norm the plant saw (Proposition 1's b).
    pub max_disturbance: f64,
    /// Solves or sweeps that failed: as in the daemon, no plan was published
    /// and the fast loop held its plan or fell back.
    pub optimizer_failures: u64,
}

/// Runs `plant` under `fast` and `optimizer` for `opts.duration_ticks` ticks.
pub fn simulate<M, D, C, S, P, const NX: usize, const NU: usize>(
    plant: &mut P,
    optimizer: &mut Optimizer<M, D, C, S, NX, NU>,
    fast: &mut FastLoop<NX, NU>,
    opts: &SimOptions<NX, NU>,
) -> Result<SimOutcome<NX, NU>, OptimizerError>
where
    M: Model<NX, NU>,
    D: Discretization<NX, NU>,
    C: Cost<NX, NU>,
    S: Solver<D, C, NX, NU>,
    P: Plant<NX, NU> + ?Sized,
{
    let names = trace_names(optimizer.model(), plant);
    let mut trace = Trace::new(names, opts.duration_ticks as usize);
    let tpi = fast.config().ticks_per_interval;
    let (steps, grid_dt) = (optimizer.problem().steps, optimizer.problem().dynamics.dt());
    let mut spare: Vec<Box<Plan<NX, NU>>> = Vec::new();
    let mut in_flight: VecDeque<(u64, Box<Plan<NX, NU>>)> = VecDeque::new();
    let mut cost = 0.0;
    let mut row = Vec::with_capacity(trace.width());
    let never = || false;
    let mut solve = |n: u64, x: SVector<f64, NX>, fast: &FastLoop<NX, NU>, spare: &mut Vec<_>| {
        let mut plan = spare
            .pop()
            .unwrap_or_else(|| Box::new(Plan::new(steps, grid_dt)));
        let req = Request {
            k: n / tpi,
            tick: n,
            x,
            state: fast.state(),
        };
        match optimizer.plan(&req, &mut plan, &never) {
            Ok(_) => Ok(plan),
            Err(e) => {
                spare.push(plan);
                Err(e)
            }
        }
    };
    let mut optimizer_failures = 0;
    for n in 0..opts.duration_ticks {
        let t = n as f64 * opts.tick_dt;
        let x = plant.measure();
        let boundary = n % tpi == 0;
        if boundary && !opts.strategy.predicts() && !(opts.ideal_zero_first && n == 0) {
            match solve(n, x, fast, &mut spare) {
                Ok(plan) => in_flight.push_back((n + opts.plan_delay_ticks, plan)),
                Err(_) => optimizer_failures += 1,
            }
        }
        while in_flight.front().is_some_and(|(due, _)| *due <= n) {
            let (_, plan) = in_flight.pop_front().expect("checked above");
            spare.extend(fast.offer(plan));
        }
        let (u, retired) = fast.tick(n, &x);
        spare.extend(retired);
        if boundary && opts.strategy.predicts() {
            match solve(n, x, fast, &mut spare) {
                Ok(plan) => in_flight.push_back((n + tpi + opts.plan_delay_ticks, plan)),
                Err(_) => optimizer_failures += 1,
            }
        }
        cost += (opts.cost)(t, &x, &u) * opts.tick_dt;
        row.clear();
        row.push(t);
        row.extend_from_slice(x.as_slice());
        row.extend_from_slice(u.as_slice());
        plant.write_own_state(&mut row);
        plant.advance(t, opts.tick_dt, &u);
        plant.write_own_input(&mut row);
        trace.push(&row);
    }
    Ok(SimOutcome {
        trace,
        cost,
        final_state: plant.measure(),
        stats: *fast.stats(),
        max_disturbance: plant.max_disturbance(),
        optimizer_failures,
    })
}

/// xᵀQx + uᵀRu: the integrand of the closed-loop cost.
pub fn stage_cost<const NX: usize, const NU: usize>(
    q: &SMatrix<f64, NX, NX>,
    r: &SMatrix<f64, NU, NU>,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> f64 {
    (x.transpose() * q * x)[(0, 0)] + (u.transpose() * r * u)[(0, 0)]
}

/// `t`, the controller's state and input names, then the plant's own.
fn trace_names<M: Model<NX, NU>, P: Plant<NX, NU> + ?Sized, const NX: usize, const NU: usize>(
    model: &M,
    plant: &P,
) -> Vec<String> {
    std::iter::once("t")
        .chain(model.state_names())
        .chain(model.input_names())
        .chain(plant.own_names().iter().copied())
        .map(str::to_owned)
        .collect()
}
