//! NE gains against re-solving the OCP from a perturbed initial state.

use crate::common::*;
use nalgebra::SVector;
use rhcd::assemble::{design, paper};
use rhcd::ne::{Gains, correction, sweep};
use rhcd::ocp::{Discretization, RiccatiSolver, Solution, Solver};

#[test]
fn corrected_input_equals_the_re_solved_optimum_for_the_linear_model() {
    let cfg = paper();
    let prob = paper::problem(&cfg, &design(&cfg).unwrap());
    let mut solver = RiccatiSolver::new(&prob).unwrap();
    let x0 = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);
    let mut sol = Solution::zeros(prob.steps, prob.dynamics.dt());
    solver.solve(&prob, &x0, &mut sol, &|| false).unwrap();
    let mut gains = Gains::zeros(prob.steps);
    sweep(&prob, &sol, &mut gains).unwrap();
    let mut perturbed = sol.clone();
    for i in 0..4 {
        for eps in [1e-3, 0.5] {
            let mut dx = SVector::<f64, 4>::zeros();
            dx[i] = eps;
            solver
                .solve(&prob, &(x0 + dx), &mut perturbed, &|| false)
                .unwrap();
            // Algorithm 1's propagation over the whole horizon (not only [0, h]).
            let mut worst: f64 = 0.0;
            for j in 0..prob.steps {
                let u = sol.u[j] + correction::delta_u(&gains, j, &dx);
                worst = worst.max((u - perturbed.u[j]).amax());
                dx = correction::propagate(&gains, j, &dx);
            }
            assert!(
                worst <= 1e-10 * (1.0 + eps * 10.0),
                "e{i}, ε = {eps}: {worst:e}"
            );
        }
    }
}

#[test]
fn sweep_along_the_solution_reproduces_the_riccati_gains() {
    // The general sweep (Hamiltonian second derivatives along x*, u*, λ*)
    // must give the x₀-independent LQ gains for a linear model.
    let cfg = paper();
    let prob = paper::problem(&cfg, &design(&cfg).unwrap());
    let mut solver = RiccatiSolver::new(&prob).unwrap();
    let mut sol = Solution::zeros(prob.steps, prob.dynamics.dt());
    solver
        .solve(
            &prob,
            &SVector::from([1.0, -3.0, 2.0, 0.5]),
            &mut sol,
            &|| false,
        )
        .unwrap();
    let mut gains = Gains::zeros(prob.steps);
    sweep(&prob, &sol, &mut gains).unwrap();
    for (ours, lq) in gains.k.iter().zip(&solver.gains().k) {
        assert!((ours - lq).amax() <= 1e-12 * lq.amax());
    }
    // Near the end of the horizon the gains differ from those at its start.
    assert!((gains.k[0] - gains.k[prob.steps - 1]).amax() > 1e-3);
}
