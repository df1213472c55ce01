//! Builds the components from a validated [`Config`]: the one place that knows
//! which concrete model, discretization, solver and plant a config means.

use crate::config::{Config, PlantKind};
use crate::control::{FastLoop, LoopConfig, Optimizer, OptimizerError, Strategy, Target};
use crate::model::{DoubleIntegrator, Unicycle};
use crate::ocp::{Problem, QuadraticCost, RiccatiSolver, SolveError, TerminalCost, ZeroOrderHold};
use crate::plant::{DoubleIntegratorPlant, Plant, UnicyclePlant};
use crate::sim::{SimOptions, SimOutcome, simulate};
use std::sync::Arc;

/// The paper's controller: double-integrator model, exact discretization,
/// Riccati solver.
pub type PaperOptimizer = Optimizer<
    DoubleIntegrator,
    ZeroOrderHold<4, 2>,
    QuadraticCost<4, 2>,
    RiccatiSolver<4, 2>,
    4,
    2,
>;

/// The OCP of `cfg` on its grid.
pub fn problem(cfg: &Config) -> Problem<ZeroOrderHold<4, 2>, QuadraticCost<4, 2>, 4, 2> {
    let o = &cfg.ocp;
    let zoh = ZeroOrderHold::new(&DoubleIntegrator, &o.q, &o.r, o.step);
    let stage = zoh.cost;
    let terminal = TerminalCost { p: o.p };
    Problem::new(zoh, QuadraticCost { stage, terminal }, o.steps)
}

/// The fast loop's parameters for `strategy`.
pub fn loop_config(cfg: &Config, strategy: Strategy, ideal_zero_first: bool) -> LoopConfig<4, 2> {
    let c = &cfg.control;
    let first_due_tick = if strategy.predicts() || ideal_zero_first {
        c.ticks_per_interval
    } else {
        0
    };
    LoopConfig {
        correction: strategy.correction(),
        ticks_per_step: c.ticks_per_step,
        ticks_per_interval: c.ticks_per_interval,
        steps: cfg.ocp.steps,
        first_due_tick,
        max_consecutive_misses: c.max_consecutive_misses,
        fallback_gain: cfg.ocp.lqr_gain,
    }
}

/// The optimizer for `strategy`.
pub fn optimizer(
    cfg: &Config,
    strategy: Strategy,
    law: LoopConfig<4, 2>,
) -> Result<PaperOptimizer, SolveError> {
    let problem = problem(cfg);
    let solver = RiccatiSolver::new(&problem)?;
    Ok(Optimizer::new(
        DoubleIntegrator,
        problem,
        solver,
        law,
        cfg.control.tick,
        strategy,
        target(cfg),
    ))
}

/// The set point r(t) of `cfg`'s reference schedule.
pub fn target(cfg: &Config) -> Target<4> {
    let reference = cfg.reference.clone();
    Arc::new(move |t| reference.at(t))
}

/// The simulated plant of `cfg`, at its initial state.
pub fn plant(cfg: &Config) -> Box<dyn Plant<4, 2> + Send> {
    let p = &cfg.plant;
    match p.kind {
        PlantKind::DoubleIntegrator => Box::new(DoubleIntegratorPlant::new(
            p.initial_state,
            cfg.disturbance,
            p.substeps,
        )),
        PlantKind::Unicycle { params, theta0 } => Box::new(UnicyclePlant::new(
            Unicycle { params },
            p.initial_state,
            theta0,
            cfg.disturbance,
            p.substeps,
        )),
    }
}

/// Simulates `cfg` under `strategy` in virtual time.
///
/// `ideal_zero_first` makes `ideal` hold u = 0 on the first interval, as
/// Algorithm 1 does: the reference against which `modified` is exact.
pub fn run_simulation(
    cfg: &Config,
    strategy: Strategy,
    ideal_zero_first: bool,
) -> Result<SimOutcome<4, 2>, OptimizerError> {
    let law = loop_config(cfg, strategy, ideal_zero_first);
    let mut optimizer = optimizer(cfg, strategy, law)?;
    let mut fast = FastLoop::new(law, cfg.ocp.step);
    let mut plant = plant(cfg);
    let opts = SimOptions {
        tick_dt: cfg.control.tick,
        duration_ticks: cfg.simulation.duration_ticks,
        plan_delay_ticks: cfg.simulation.plan_delay_ticks,
        strategy,
        ideal_zero_first,
        q: cfg.ocp.q,
        r: cfg.ocp.r,
        target: target(cfg),
    };
    simulate(plant.as_mut(), &mut optimizer, &mut fast, &opts)
}
