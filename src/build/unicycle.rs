//! The direct controller: it plans on the unicycle itself (x, y, θ, v, ω;
//! inputs F, τ), RK4-discretized, with the paper's cost on the output point
//! and R on (F, τ), solved by DDP.

use super::{BuildError, Design, Parts, ddp_settings, design, loop_config};
use crate::config::{Config, PlantKind};
use crate::control::{FallbackLaw, Optimizer, Target};
use crate::model::Unicycle;
use crate::ocp::{DdpSolver, OutputCost, Problem, Rk4};
use crate::plant::DirectUnicyclePlant;
use crate::score::tracking_integrand;
use nalgebra::{SMatrix, SVector, Vector2};
use std::sync::Arc;

/// The direct unicycle OCP.
pub type UnicycleProblem = Problem<Rk4<Unicycle>, OutputCost, 5, 2>;
/// The direct unicycle optimizer.
pub type UnicycleOptimizer = Optimizer<Unicycle, Rk4<Unicycle>, OutputCost, DdpSolver<5, 2>, 5, 2>;

/// The unicycle of `cfg`'s plant and its initial heading.
fn robot(cfg: &Config) -> (Unicycle, f64) {
    match cfg.plant.kind {
        PlantKind::Unicycle { params, theta0 } => (Unicycle { params }, theta0),
        PlantKind::DoubleIntegrator => {
            unreachable!("validated: model unicycle needs plant unicycle")
        }
    }
}

/// The OCP of `cfg` for the direct unicycle controller: Q and P (from
/// `design`) on the output point, R on (F, τ).
pub fn problem(cfg: &Config, design: &Design) -> UnicycleProblem {
    let (m, _) = robot(cfg);
    let o = &cfg.ocp;
    let cost = OutputCost {
        model: m,
        q: o.q,
        r: o.r,
        p: design.p,
        dt: cfg.grid.grid_step,
    };
    Problem::new(Rk4::new(m, cfg.grid.grid_step), cost, cfg.grid.steps).with_bounds(cfg.bounds)
}

/// The set point of the direct controller: the state whose output point is at
/// the reference (positions shifted; the cost is translation invariant).
fn target(cfg: &Config) -> Target<5> {
    let reference = cfg.reference.clone();
    Arc::new(move |t| {
        let p = reference.at(t);
        SVector::from([p[0], p[2], 0.0, 0.0, 0.0])
    })
}

/// The direct unicycle controller and plant. Its terminal law is the paper's
/// LQR law on the output point, u = −K(y − r), through the feedback linearization.
pub fn parts(cfg: &Config) -> Result<Parts<5, 2>, BuildError> {
    let (m, theta0) = robot(cfg);
    let design = design(cfg)?;
    let k: SMatrix<f64, 2, 4> = design.lqr_gain;
    let fallback: FallbackLaw<5, 2> = Arc::new(move |x, r| {
        let u_out: Vector2<f64> = -(k * m.output(&(x - r)));
        m.linearizing_input(x, &u_out)
    });
    let loop_config = loop_config(cfg, fallback, target(cfg), cfg.bounds);
    let problem = problem(cfg, &design);
    // Warm starts end with the terminal law (in the solver's coordinates).
    let terminal_law = loop_config.fallback.clone();
    let zero = SVector::<f64, 5>::zeros();
    let solver = DdpSolver::new(problem.steps, cfg.grid.grid_step, ddp_settings(cfg))
        .with_tail(Arc::new(move |x| terminal_law(x, &zero)));
    let planner: UnicycleOptimizer = Optimizer::new(
        m,
        problem,
        solver,
        loop_config.clone(),
        cfg.control.strategy,
        target(cfg),
    );
    let p = &cfg.plant;
    let plant = Box::new(DirectUnicyclePlant::new(
        m,
        p.initial_state,
        theta0,
        cfg.disturbance,
        p.substeps,
    ));
    let (q, r, target) = (cfg.ocp.q, cfg.ocp.r, target(cfg));
    Ok(Parts {
        planner: Box::new(planner),
        loop_config,
        plant,
        cost: Arc::new(move |t, x, u| tracking_integrand(&q, &r, &m.output(&(x - target(t))), u)),
    })
}
