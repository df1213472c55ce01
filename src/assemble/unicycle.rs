//! The direct controller: it plans on the unicycle itself (x, y, θ, v, ω;
//! inputs F, τ), RK4-discretized, with the paper's cost on the output point
//! and R on (F, τ), solved by DDP.

use super::constraints::{Constraints, check_waypoints};
use super::{
    AssembleError, Design, Parts, PlantParts, ddp_settings, design, estimator, loop_config,
};
use crate::config::{Config, PlantKind};
use crate::control::{Angles, FallbackLaw, Optimizer, VectorField};
use crate::model::{Model, ModelSpec, Unicycle, UnicycleParams};
use crate::ocp::continuation::continued_factor;
use crate::ocp::{Continuation, DdpSettings, DdpSolver, OutputCost, Problem, Rk4, TailPolicy};
use crate::plant::{DirectUnicyclePlant, Plant};
use crate::score::tracking_integrand;
use nalgebra::{SMatrix, SVector, Vector2, Vector4};
use std::sync::Arc;

/// The direct unicycle OCP.
pub type UnicycleProblem = Problem<Rk4<Unicycle>, OutputCost, 5, 2>;
/// The direct unicycle solver: DDP, cold solves by grid continuation.
pub type UnicycleSolver = Continuation<Rk4<Unicycle>, OutputCost, 5, 2>;
/// The direct unicycle optimizer.
pub type UnicycleOptimizer = Optimizer<Unicycle, Rk4<Unicycle>, OutputCost, UnicycleSolver, 5, 2>;

/// The unicycle of `cfg`'s plant and its initial heading.
fn robot(cfg: &Config) -> (Unicycle, f64) {
    match cfg.plant.kind {
        PlantKind::Unicycle { params, theta0 } => (Unicycle { params }, theta0),
        PlantKind::DoubleIntegrator | PlantKind::Named => {
            unreachable!("validated: model unicycle needs plant unicycle")
        }
    }
}

/// The OCP of `cfg` for the direct unicycle controller: Q and P (from
/// `design`) on the output point, R on (F, τ).
pub fn problem(cfg: &Config, design: &Design) -> UnicycleProblem {
    problem_on(cfg, design, cfg.grid.grid_step, cfg.grid.steps)
}

/// The same OCP on a grid of `steps` steps of `step`.
fn problem_on(cfg: &Config, design: &Design, step: f64, steps: usize) -> UnicycleProblem {
    let (m, _) = robot(cfg);
    let o = &cfg.ocp;
    let cost = OutputCost {
        model: m,
        q: o.q,
        r: o.r,
        p: design.p,
        dt: step,
    };
    let problem = Problem::new(Rk4::new(m, step), cost, steps);
    Constraints::of(cfg).on(problem, &lift(&cfg.reference.at(0.0)))
}

/// The direct controller's constraints: it rests at a set point with F = τ = 0.
pub(super) fn constraints(cfg: &Config) -> Result<Constraints<5, 2>, AssembleError> {
    Constraints::holding(cfg, &SVector::zeros())
}

/// The paper's LQR law on the output point through the feedback
/// linearization, u = −K(y(x) − y(r)): the terminal law.
fn terminal_law(m: Unicycle, design: &Design) -> FallbackLaw<5, 2> {
    let k: SMatrix<f64, 2, 4> = design.lqr_gain;
    Arc::new(move |x, r| {
        let u_out: Vector2<f64> = -(k * m.output(&(x - r)));
        m.linearizing_input(x, &u_out)
    })
}

/// Refined until the KKT residuals are met, with the exact Hessian:
/// Gauss-Newton steps missed three of the 40 stored peer cases and took
/// more iterations on the unicycle, whose costates are small.
fn tuned(s: DdpSettings) -> DdpSettings {
    DdpSettings { refine: true, ..s }
}

/// The DDP on [`problem`]'s grid that [`solver`] warm starts with: its tail
/// the terminal law, its other cold starts the reversed law and the states
/// held at x₀.
pub fn fine_solver(cfg: &Config, design: &Design) -> DdpSolver<5, 2> {
    let (tail, reverse) = policies(cfg, design);
    DdpSolver::new(cfg.grid.steps, cfg.grid.grid_step, tuned(ddp_settings(cfg)))
        .with_tail(tail)
        .with_starts(vec![reverse])
        .with_held_start(SVector::zeros())
}

/// The terminal law, and its twin steering a point L_a behind the axle, in
/// the solver's coordinates (relative to the set point).
fn policies(cfg: &Config, design: &Design) -> (TailPolicy<5, 2>, TailPolicy<5, 2>) {
    let (m, _) = robot(cfg);
    let law = terminal_law(m, design);
    let zero = SVector::<f64, 5>::zeros();
    let tail: TailPolicy<5, 2> = Arc::new(move |x| law(x, &zero));
    // The same law steering a point L_a behind the axle: the robot backs
    // up. Where the target lies behind, the optimum is often in that basin.
    let reverse = terminal_law(
        Unicycle {
            params: UnicycleParams {
                la: -m.params.la,
                ..m.params
            },
        },
        design,
    );
    let reverse: TailPolicy<5, 2> = Arc::new(move |x| reverse(x, &zero));
    (tail, reverse)
}

/// The solver of [`problem`]: warm starts end with the terminal law (in the
/// solver's coordinates, relative to the set point), cold solves start from
/// it, on a coarser grid when N is long enough
/// ([`crate::ocp::continuation::continued_factor`]).
pub fn solver(cfg: &Config, design: &Design) -> UnicycleSolver {
    let (step, steps) = (cfg.grid.grid_step, cfg.grid.steps);
    let solver = Continuation::new(fine_solver(cfg, design));
    match continued_factor(steps) {
        Some(k) => {
            let (tail, reverse) = policies(cfg, design);
            let coarse = problem_on(cfg, design, step * k as f64, steps / k);
            let cold = tuned(DdpSettings {
                warm_shift: None,
                ..ddp_settings(cfg)
            });
            let coarse_solver = DdpSolver::new(coarse.steps, step * k as f64, cold)
                .with_tail(tail)
                .with_starts(vec![reverse])
                .with_held_start(SVector::zeros());
            solver.with_coarse(coarse, coarse_solver, k)
        }
        None => solver,
    }
}

/// The set point of the direct controller: the state whose output point is at
/// the reference (positions shifted; the cost is translation invariant).
fn lift(p: &Vector4<f64>) -> SVector<f64, 5> {
    SVector::from([p[0], p[2], 0.0, 0.0, 0.0])
}

/// The direct controller's plant: the unicycle driven by (F, τ), measured in full.
pub fn plant(cfg: &Config) -> Box<dyn Plant<5, 2> + Send> {
    let (m, theta0) = robot(cfg);
    let p = &cfg.plant;
    Box::new(DirectUnicyclePlant::new(
        m,
        p.initial_state,
        theta0,
        cfg.disturbance,
        p.substeps,
    ))
}

/// The direct controller's plant alone, measured in the unicycle's coordinates.
pub fn plant_parts(cfg: &Config) -> PlantParts<5, 2> {
    let (m, _) = robot(cfg);
    PlantParts {
        plant: plant(cfg),
        state_names: m.state_names(),
        input_names: m.input_names(),
    }
}

/// The direct unicycle controller and plant. Its terminal law is the paper's
/// LQR law on the output point, u = −K(y − r), through the feedback linearization.
pub fn parts(cfg: &Config) -> Result<Parts<5, 2>, AssembleError> {
    let (m, _) = robot(cfg);
    let design = design(cfg)?;
    let constraints = constraints(cfg)?;
    let f: VectorField<5, 2> = Arc::new(move |x, u| Model::f(&m, x, u));
    let rest = lift(&cfg.reference.at(0.0));
    let slopes = (
        m.f_x(&rest, &Vector2::zeros()),
        m.f_u(&rest, &Vector2::zeros()),
    );
    let estimator = estimator::estimator(
        cfg,
        &m.state_names(),
        <Unicycle as ModelSpec<5, 2, 4>>::DISTURBED,
        slopes,
    )?;
    let loop_config = loop_config(
        cfg,
        (terminal_law(m, &design), f),
        Arc::new(lift),
        &constraints,
        (Angles(<Unicycle as ModelSpec<5, 2, 4>>::ANGLES), estimator),
    );
    let problem = problem(cfg, &design);
    let solver = solver(cfg, &design);
    let planner: UnicycleOptimizer = Optimizer::new(
        m,
        problem,
        solver,
        loop_config.clone(),
        cfg.control.strategy,
    );
    check_waypoints(&planner, cfg)?;
    let (q, r) = (cfg.ocp.q, cfg.ocp.r);
    Ok(Parts {
        planner: Box::new(planner),
        loop_config,
        plant: plant(cfg),
        cost: Arc::new(move |x, p, u| tracking_integrand(&q, &r, &m.output(&(x - lift(p))), u)),
    })
}
