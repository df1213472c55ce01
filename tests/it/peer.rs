//! Our Riccati solver against an independent peer: the same OCP as a sparse
//! QP solved by Clarabel (interior point).

use crate::common::*;
use rhcd::ocp::{Discretization, RiccatiSolver, Solution, Solver};

#[path = "../../benches/support/lq_qp.rs"]
mod lq_qp;

#[test]
fn first_input_matches_clarabel_on_the_papers_problem() {
    let prob = rhcd::assemble::paper::problem(&paper(), &rhcd::assemble::design(&paper()).unwrap());
    let x0 = [6.0, 2.0, 5.0, -4.0];
    let mut solver = RiccatiSolver::new(&prob).unwrap();
    let mut sol = Solution::zeros(prob.steps, prob.dynamics.dt());
    solver
        .solve(&prob, &x0.into(), &mut sol, &|| false)
        .unwrap();
    let theirs = lq_qp::LqQp::new(&prob).first_input(&x0);
    for (j, t) in theirs.iter().enumerate() {
        assert!(
            (sol.u[0][j] - t).abs() <= 1e-6,
            "u0[{j}]: {} vs {t}",
            sol.u[0][j]
        );
    }
}

/// The paper's OCP with its speed ṗₓ bounded below by −1.5 m/s (the plan
/// without it falls to about −2.8 m/s), solved as `rhcd solve` does it (DDP
/// with the augmented Lagrangian) and as a QP with the bound as linear
/// inequalities by Clarabel: the same optimum, and the bound costs something.
#[test]
fn a_state_bound_on_the_papers_problem_reaches_clarabels_optimum() {
    let cfg = paper_edited(
        "tick = 0.001",
        "tick = 0.001\nstate_min = [-inf, -1.5, -inf, -inf]",
    );
    let ours = rhcd::solve::run(&cfg).unwrap();
    let prob = rhcd::assemble::paper::problem(&cfg, &rhcd::assemble::design(&cfg).unwrap());
    let x0 = [6.0, 2.0, 5.0, -4.0];
    let (cost, u0) = lq_qp::LqQp::new(&prob).solve(&x0);
    let free = rhcd::assemble::paper::problem(&paper(), &rhcd::assemble::design(&paper()).unwrap());
    let (free_cost, _) = lq_qp::LqQp::new(&free).solve(&x0);
    eprintln!(
        "rhcd {:.9} in {} iterations, Clarabel {cost:.9}, unbounded {free_cost:.9}",
        ours.cost, ours.iterations
    );
    assert!(ours.converged && ours.state_violation <= 1e-4);
    assert!(cost > free_cost * 1.01, "the bound is active");
    assert!(
        (ours.cost - cost).abs() <= 1e-6 * cost,
        "{} against {cost}",
        ours.cost
    );
    for (j, t) in u0.iter().enumerate() {
        assert!(
            (ours.u0[j] - t).abs() <= 1e-4,
            "u0[{j}]: {} vs {t}",
            ours.u0[j]
        );
    }
}
