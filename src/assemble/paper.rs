//! The paper's controller: the output point as a double integrator (eq. 20),
//! exactly discretized, solved by the Riccati recursion (DDP when U bounds
//! the inputs); its plant is eq. 22 or the unicycle through the feedback
//! linearization (eq. 21).

use super::constraints::{Constraints, check_waypoints};
use super::{
    AssembleError, Design, Parts, PlantParts, ddp_settings, design, estimator, loop_config,
};
use crate::config::{Config, PlantKind};
use crate::control::{Angles, FallbackLaw, LoopConfig, Optimizer, VectorField};
use crate::model::{DoubleIntegrator, Model, Unicycle};
use crate::ocp::{
    DdpSolver, LinearDiscretization, Problem, QuadraticCost, RiccatiSolver, Solution, SolveError,
    SolveReport, Solver, TerminalCost, ZeroOrderHold,
};
use crate::plant::{DoubleIntegratorPlant, Plant, UnicyclePlant};
use crate::score::tracking_integrand;
use nalgebra::{SVector, Vector4};
use std::sync::Arc;

/// The paper's solver: exact Riccati, or DDP when U bounds the inputs.
#[derive(Clone, Debug)]
pub enum PaperSolver {
    /// Unconstrained: exact.
    Riccati(RiccatiSolver<4, 2>),
    /// Bounded inputs (boxed: its workspace is larger than the Riccati's).
    Ddp(Box<DdpSolver<4, 2>>),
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

    fn same_start_next(&mut self) {
        if let PaperSolver::Ddp(s) = self {
            Solver::<D, QuadraticCost<4, 2>, 4, 2>::same_start_next(s.as_mut());
        }
    }

    fn forget(&mut self) {
        if let PaperSolver::Ddp(s) = self {
            s.reset();
        }
    }
}

/// The paper's OCP: double integrator, exact discretization.
pub type PaperProblem = Problem<ZeroOrderHold<4, 2>, QuadraticCost<4, 2>, 4, 2>;
/// The paper's optimizer.
pub type PaperOptimizer =
    Optimizer<DoubleIntegrator, ZeroOrderHold<4, 2>, QuadraticCost<4, 2>, PaperSolver, 4, 2>;

/// The paper controller's constraints: its set points are held at rest by u = 0.
pub(super) fn constraints(cfg: &Config) -> Result<Constraints<4, 2>, AssembleError> {
    Constraints::holding(cfg, &SVector::zeros())
}

/// The OCP of `cfg` for the paper's controller, with P from `design`.
pub fn problem(cfg: &Config, design: &Design) -> PaperProblem {
    let o = &cfg.ocp;
    let zoh = ZeroOrderHold::new(&DoubleIntegrator, &o.q, &o.r, cfg.grid.grid_step);
    let stage = zoh.cost;
    let terminal = TerminalCost { p: design.p };
    let problem = Problem::new(zoh, QuadraticCost { stage, terminal }, cfg.grid.steps);
    Constraints::of(cfg).on(problem, &lift(&cfg.reference.at(0.0)))
}

/// The paper's state is the output point: a set point is its own state.
fn lift(p: &Vector4<f64>) -> SVector<f64, 4> {
    *p
}

/// The paper controller's fast-loop parameters; its terminal law is the LQR
/// law u = −K(x − r).
pub fn paper_loop_config(cfg: &Config, design: &Design) -> LoopConfig<4, 2> {
    let k = design.lqr_gain;
    let fallback: FallbackLaw<4, 2> = Arc::new(move |x, r| -(k * (x - r)));
    let f: VectorField<4, 2> = Arc::new(|x, u| DoubleIntegrator.f(x, u));
    let rest = lift(&cfg.reference.at(0.0));
    let a = DoubleIntegrator.f_x(&rest, &SVector::zeros());
    let disturbed = <DoubleIntegrator as crate::model::ModelSpec<4, 2, 4>>::DISTURBED;
    loop_config(
        cfg,
        (fallback, f),
        Arc::new(lift),
        &Constraints::of(cfg),
        (Angles::NONE, estimator::unchecked(cfg, disturbed, a)),
    )
}

/// The paper's optimizer, replaying `loop_config` in its prediction: the
/// exact Riccati recursion, or DDP when anything bounds the plans or the
/// reference is a trajectory (the Riccati roll-out uᵢ = −Kᵢxᵢ has no
/// feed-forward for a set point that moves within the horizon).
pub fn optimizer(
    cfg: &Config,
    design: &Design,
    loop_config: LoopConfig<4, 2>,
) -> Result<PaperOptimizer, SolveError> {
    let problem = problem(cfg, design);
    let iterative =
        problem.bounds.is_some() || problem.state_bounds.is_some() || cfg.reference.previews();
    let solver = match iterative {
        false => PaperSolver::Riccati(RiccatiSolver::new(&problem)?),
        true => {
            // Warm starts end with the terminal law (in the solver's coordinates).
            let k = design.lqr_gain;
            let solver = DdpSolver::new(problem.steps, cfg.grid.grid_step, ddp_settings(cfg));
            PaperSolver::Ddp(Box::new(solver.with_tail(Arc::new(move |x| -(k * x)))))
        }
    };
    Ok(Optimizer::new(
        DoubleIntegrator,
        problem,
        solver,
        loop_config,
        cfg.control.strategy,
    ))
}

/// The paper's plant: eq. 22, or the unicycle through the feedback linearization.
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
        PlantKind::Named => unreachable!("validated: a named plant goes with its named model"),
    }
}

/// The paper's plant alone, measured in the double integrator's coordinates.
pub fn plant_parts(cfg: &Config) -> PlantParts<4, 2> {
    PlantParts {
        plant: plant(cfg),
        state_names: DoubleIntegrator.state_names(),
        input_names: DoubleIntegrator.input_names(),
    }
}

/// The paper's controller and plant.
pub fn parts(cfg: &Config) -> Result<Parts<4, 2>, AssembleError> {
    let design = design(cfg)?;
    constraints(cfg)?;
    let loop_config = paper_loop_config(cfg, &design);
    let planner = optimizer(cfg, &design, loop_config.clone())?;
    check_waypoints(&planner, cfg)?;
    let (q, r) = (cfg.ocp.q, cfg.ocp.r);
    Ok(Parts {
        planner: Box::new(planner),
        loop_config,
        plant: plant(cfg),
        cost: Arc::new(move |x, p, u| tracking_integrand(&q, &r, &(x - lift(p)), u)),
    })
}
