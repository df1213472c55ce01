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
