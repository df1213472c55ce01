//! Builds the components from a validated [`Config`]: the one place that knows
//! which concrete model, discretization, cost, solver and plant a config means.
//!
//! Two controllers: the paper's (double-integrator model of the output point,
//! exact discretization, Riccati solver — or DDP when inputs are bounded) and
//! the direct one (the unicycle itself, RK4, output-point cost, DDP).

use crate::config::{Config, ModelKind, PlantKind};
use crate::control::{
    FallbackLaw, FastLoop, LoopConfig, LoopStats, Optimizer, OptimizerError, Strategy, Target,
};
use crate::model::{DoubleIntegrator, Model, Unicycle};
use crate::ocp::{
    Cost, DdpSettings, DdpSolver, Discretization, LinearDiscretization, OutputCost, Problem,
    QuadraticCost, RiccatiSolver, Rk4, Solution, SolveError, SolveReport, Solver, TerminalCost,
    ZeroOrderHold,
};
use crate::plant::{DirectUnicyclePlant, DoubleIntegratorPlant, Plant, UnicyclePlant};
use crate::sim::{ClosedLoopCost, SimOptions, Trace, simulate, stage_cost};
use nalgebra::{SMatrix, SVector, Vector2, Vector4};
use std::sync::Arc;

/// The paper's solver: exact Riccati, or DDP when U bounds the inputs.
#[derive(Clone, Debug)]
pub enum PaperSolver {
    /// Unconstrained: exact.
    Riccati(RiccatiSolver<4, 2>),
    /// Bounded inputs.
    Ddp(DdpSolver<4, 2>),
}

impl<D: LinearDiscretization<4, 2>> Solver<D, QuadraticCost<4, 2>, 4, 2> for PaperSolver {
    fn solve(
        &mut self,
        problem: &Problem<D, QuadraticCost<4, 2>, 4, 2>,
        x0: &SVector<f64, 4>,
        out: &mut Solution<4, 2>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, SolveError> {
        match self {
            PaperSolver::Riccati(s) => s.solve(problem, x0, out, stop),
            PaperSolver::Ddp(s) => s.solve(problem, x0, out, stop),
        }
    }
}

/// The paper's OCP: double integrator, exact discretization.
pub type PaperProblem = Problem<ZeroOrderHold<4, 2>, QuadraticCost<4, 2>, 4, 2>;
/// The paper's optimizer.
pub type PaperOptimizer =
    Optimizer<DoubleIntegrator, ZeroOrderHold<4, 2>, QuadraticCost<4, 2>, PaperSolver, 4, 2>;
/// The direct unicycle OCP.
pub type UnicycleProblem = Problem<Rk4<Unicycle>, OutputCost, 5, 2>;
/// The direct unicycle optimizer.
pub type UnicycleOptimizer = Optimizer<Unicycle, Rk4<Unicycle>, OutputCost, DdpSolver<5, 2>, 5, 2>;

/// Everything one controller needs, for either driver.
pub struct Parts<M, D, C, S, const NX: usize, const NU: usize> {
    /// The optimizer component.
    pub optimizer: Optimizer<M, D, C, S, NX, NU>,
    /// The fast loop's parameters.
    pub law: LoopConfig<NX, NU>,
    /// The simulated plant, at its initial state.
    pub plant: Box<dyn Plant<NX, NU> + Send>,
    /// The closed-loop cost's integrand.
    pub cost: ClosedLoopCost<NX, NU>,
}

/// The OCP of `cfg` for the paper's controller.
pub fn problem(cfg: &Config) -> PaperProblem {
    let o = &cfg.ocp;
    let zoh = ZeroOrderHold::new(&DoubleIntegrator, &o.q, &o.r, o.step);
    let stage = zoh.cost;
    let terminal = TerminalCost { p: o.p };
    Problem::new(zoh, QuadraticCost { stage, terminal }, o.steps).with_bounds(cfg.bounds)
}

/// The unicycle of `cfg`'s plant.
fn robot(cfg: &Config) -> Option<(Unicycle, f64)> {
    match cfg.plant.kind {
        PlantKind::Unicycle { params, theta0 } => Some((Unicycle { params }, theta0)),
        PlantKind::DoubleIntegrator => None,
    }
}

/// The OCP of `cfg` for the direct unicycle controller: Q and P on the output
/// point, R on (F, τ).
pub fn unicycle_problem(cfg: &Config) -> UnicycleProblem {
    let (m, _) = robot(cfg).expect("validated: model unicycle needs plant unicycle");
    let o = &cfg.ocp;
    let cost = OutputCost {
        model: m,
        q: o.q,
        r: o.r,
        p: o.p,
        dt: o.step,
    };
    Problem::new(Rk4::new(m, o.step), cost, o.steps).with_bounds(cfg.bounds)
}

/// The set point r(t) in output coordinates (pₓ, 0, p_y, 0).
fn reference(cfg: &Config) -> impl Fn(f64) -> Vector4<f64> + Send + Sync + 'static {
    let reference = cfg.reference.clone();
    move |t| reference.at(t)
}

/// The set point r(t) of the paper's controller.
pub fn target(cfg: &Config) -> Target<4> {
    Arc::new(reference(cfg))
}

/// The set point of the direct controller: the state whose output point is at
/// the reference (positions shifted; the cost is translation invariant).
fn unicycle_target(cfg: &Config) -> Target<5> {
    let r = reference(cfg);
    Arc::new(move |t| {
        let p = r(t);
        SVector::from([p[0], p[2], 0.0, 0.0, 0.0])
    })
}

fn loop_config<const NX: usize, const NU: usize>(
    cfg: &Config,
    strategy: Strategy,
    ideal_zero_first: bool,
    fallback: FallbackLaw<NX, NU>,
    bounds: Option<crate::ocp::InputBounds<NU>>,
) -> LoopConfig<NX, NU> {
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
        fallback,
        bounds,
    }
}

/// The paper controller's fast-loop parameters; its terminal law is the LQR
/// law u = −K(x − r).
pub fn paper_loop_config(
    cfg: &Config,
    strategy: Strategy,
    ideal_zero_first: bool,
) -> LoopConfig<4, 2> {
    let k = cfg.ocp.lqr_gain;
    let fallback: FallbackLaw<4, 2> = Arc::new(move |x, r| -(k * (x - r)));
    loop_config(cfg, strategy, ideal_zero_first, fallback, cfg.bounds)
}

/// The DDP settings of the daemon and simulator: warm start from the previous
/// plan shifted by one sampling period, stop at the deadline.
fn ddp_settings(cfg: &Config) -> DdpSettings {
    let shift = (cfg.control.ticks_per_interval / cfg.control.ticks_per_step) as usize;
    DdpSettings {
        max_iterations: 200,
        tolerance: 1e-10,
        warm_shift: Some(shift),
    }
}

/// The paper's optimizer for `strategy`.
pub fn optimizer(
    cfg: &Config,
    strategy: Strategy,
    law: LoopConfig<4, 2>,
) -> Result<PaperOptimizer, SolveError> {
    let problem = problem(cfg);
    let solver = match cfg.bounds {
        None => PaperSolver::Riccati(RiccatiSolver::new(&problem)?),
        Some(_) => {
            // Warm starts end with the terminal law (in the solver's coordinates).
            let k = cfg.ocp.lqr_gain;
            let solver = DdpSolver::new(problem.steps, problem.dynamics.dt(), ddp_settings(cfg));
            PaperSolver::Ddp(solver.with_tail(Arc::new(move |x| -(k * x))))
        }
    };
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

/// The paper's plant: eq. 22, or the unicycle through the feedback linearization.
pub fn plant(cfg: &Config) -> Box<dyn Plant<4, 2> + Send> {
    let p = &cfg.plant;
    match robot(cfg) {
        None => Box::new(DoubleIntegratorPlant::new(
            p.initial_state,
            cfg.disturbance,
            p.substeps,
        )),
        Some((m, theta0)) => Box::new(UnicyclePlant::new(
            m,
            p.initial_state,
            theta0,
            cfg.disturbance,
            p.substeps,
        )),
    }
}

/// The paper's controller and plant.
pub fn paper_parts(
    cfg: &Config,
    strategy: Strategy,
    ideal_zero_first: bool,
) -> Result<
    Parts<DoubleIntegrator, ZeroOrderHold<4, 2>, QuadraticCost<4, 2>, PaperSolver, 4, 2>,
    SolveError,
> {
    let law = paper_loop_config(cfg, strategy, ideal_zero_first);
    let (q, r, target) = (cfg.ocp.q, cfg.ocp.r, target(cfg));
    Ok(Parts {
        optimizer: optimizer(cfg, strategy, law.clone())?,
        law,
        plant: plant(cfg),
        cost: Arc::new(move |t, x, u| stage_cost(&q, &r, &(x - target(t)), u)),
    })
}

/// The direct unicycle controller and plant. Its terminal law is the paper's
/// LQR law on the output point, u = −K(y − r), through the feedback linearization.
pub fn unicycle_parts(
    cfg: &Config,
    strategy: Strategy,
    ideal_zero_first: bool,
) -> Result<Parts<Unicycle, Rk4<Unicycle>, OutputCost, DdpSolver<5, 2>, 5, 2>, SolveError> {
    let (m, theta0) = robot(cfg).expect("validated: model unicycle needs plant unicycle");
    let k: SMatrix<f64, 2, 4> = cfg.ocp.lqr_gain;
    let fallback: FallbackLaw<5, 2> = Arc::new(move |x, r| {
        let u_out: Vector2<f64> = -(k * m.output(&(x - r)));
        m.linearizing_input(x, &u_out)
    });
    let law = loop_config(cfg, strategy, ideal_zero_first, fallback, cfg.bounds);
    let problem = unicycle_problem(cfg);
    // Warm starts end with the terminal law (in the solver's coordinates).
    let terminal_law = law.fallback.clone();
    let zero = SVector::<f64, 5>::zeros();
    let solver = DdpSolver::new(problem.steps, problem.dynamics.dt(), ddp_settings(cfg))
        .with_tail(Arc::new(move |x| terminal_law(x, &zero)));
    let optimizer = Optimizer::new(
        m,
        problem,
        solver,
        law.clone(),
        cfg.control.tick,
        strategy,
        unicycle_target(cfg),
    );
    let p = &cfg.plant;
    let plant = Box::new(DirectUnicyclePlant::new(
        m,
        p.initial_state,
        theta0,
        cfg.disturbance,
        p.substeps,
    ));
    let (q, r, target) = (cfg.ocp.q, cfg.ocp.r, unicycle_target(cfg));
    let cost: ClosedLoopCost<5, 2> =
        Arc::new(move |t, x, u| stage_cost(&q, &r, &m.output(&(x - target(t))), u));
    Ok(Parts {
        optimizer,
        law,
        plant,
        cost,
    })
}

/// A finished simulation, whatever the controller's dimensions.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// One row per tick.
    pub trace: Trace,
    /// ∫ ℓ(t, x, u) dt over the run.
    pub cost: f64,
    /// The controller's state names and the state after the last tick.
    pub final_state: Vec<(&'static str, f64)>,
    /// The fast loop's counters.
    pub stats: LoopStats,
    /// The largest disturbance norm the plant saw (Proposition 1's b).
    pub max_disturbance: f64,
    /// Failed solves (no plan published for those intervals).
    pub optimizer_failures: u64,
}

impl RunReport {
    /// |x(T_end)| over the controller's state.
    pub fn final_norm(&self) -> f64 {
        self.final_state
            .iter()
            .map(|(_, v)| v * v)
            .sum::<f64>()
            .sqrt()
    }
}

fn simulate_parts<M, D, C, S, const NX: usize, const NU: usize>(
    cfg: &Config,
    strategy: Strategy,
    ideal_zero_first: bool,
    mut parts: Parts<M, D, C, S, NX, NU>,
) -> Result<RunReport, OptimizerError>
where
    M: Model<NX, NU>,
    D: Discretization<NX, NU>,
    C: Cost<NX, NU>,
    S: Solver<D, C, NX, NU>,
{
    let mut fast = FastLoop::new(parts.law.clone(), cfg.ocp.step);
    let opts = SimOptions {
        tick_dt: cfg.control.tick,
        duration_ticks: cfg.simulation.duration_ticks,
        plan_delay_ticks: cfg.simulation.plan_delay_ticks,
        strategy,
        ideal_zero_first,
        cost: parts.cost.clone(),
    };
    let run = simulate(parts.plant.as_mut(), &mut parts.optimizer, &mut fast, &opts)?;
    let names = parts.optimizer.model().state_names();
    Ok(RunReport {
        final_state: names
            .into_iter()
            .zip(run.final_state.iter().copied())
            .collect(),
        trace: run.trace,
        cost: run.cost,
        stats: run.stats,
        max_disturbance: run.max_disturbance,
        optimizer_failures: run.optimizer_failures,
    })
}

/// Simulates `cfg` under `strategy` in virtual time.
///
/// `ideal_zero_first` makes `ideal` hold u = 0 on the first interval, as
/// Algorithm 1 does: the reference against which `modified` is exact.
pub fn run_simulation(
    cfg: &Config,
    strategy: Strategy,
    ideal_zero_first: bool,
) -> Result<RunReport, OptimizerError> {
    match cfg.model {
        ModelKind::DoubleIntegrator => simulate_parts(
            cfg,
            strategy,
            ideal_zero_first,
            paper_parts(cfg, strategy, ideal_zero_first)?,
        ),
        ModelKind::Unicycle => simulate_parts(
            cfg,
            strategy,
            ideal_zero_first,
            unicycle_parts(cfg, strategy, ideal_zero_first)?,
        ),
    }
}
