//! The OCP solver and terminal weights against independent computations.

use crate::common::*;
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use rhcd::model::{DoubleIntegrator, LinearModel};
use rhcd::ocp::{
    Discretization, Problem, QuadraticCost, RiccatiSolver, Solution, Solver, TerminalCost,
    ZeroOrderHold, terminal,
};

type Zoh = ZeroOrderHold<4, 2>;

fn problem(
    step: f64,
    steps: usize,
    p: SMatrix<f64, 4, 4>,
) -> Problem<Zoh, QuadraticCost<4, 2>, 4, 2> {
    let (q, r) = (SMatrix::identity(), SMatrix::identity());
    let zoh = ZeroOrderHold::new(&DoubleIntegrator, &q, &r, step);
    let stage = zoh.cost;
    Problem::new(
        zoh,
        QuadraticCost {
            stage,
            terminal: TerminalCost { p },
        },
        steps,
    )
}

fn solve(p: &Problem<Zoh, QuadraticCost<4, 2>, 4, 2>, x0: &SVector<f64, 4>) -> Solution<4, 2> {
    let mut solver = RiccatiSolver::new(p).unwrap();
    let mut sol = Solution::zeros(p.steps, p.dynamics.dt());
    solver.solve(p, x0, &mut sol, &|| false).unwrap();
    sol
}

fn x0() -> SVector<f64, 4> {
    SVector::from([6.0, 2.0, 5.0, -4.0])
}

#[test]
fn riccati_solution_matches_the_condensed_quadratic_program() {
    // Independent oracle: write J as a dense quadratic in all inputs U,
    // X = Φx₀ + ΓU, and solve H U = −g directly.
    let cfg = paper();
    let prob = problem(0.05, 20, rhcd::assemble::design(&cfg).unwrap().p);
    let sol = solve(&prob, &x0());
    let (n, nx, nu) = (prob.steps, 4, 2);
    let (a, b) = (prob.dynamics.a, prob.dynamics.b);
    let c = prob.dynamics.cost;
    let mut phi = DMatrix::<f64>::zeros((n + 1) * nx, nx);
    let mut gamma = DMatrix::<f64>::zeros((n + 1) * nx, n * nu);
    let mut ai = SMatrix::<f64, 4, 4>::identity();
    for i in 0..=n {
        phi.view_mut((i * nx, 0), (nx, nx)).copy_from(&ai);
        for j in 0..i {
            let mut m = b;
            for _ in 0..(i - 1 - j) {
                m = a * m;
            }
            gamma.view_mut((i * nx, j * nu), (nx, nu)).copy_from(&m);
        }
        ai = a * ai;
    }
    let mut qbar = DMatrix::<f64>::zeros((n + 1) * nx, (n + 1) * nx);
    let mut nbar = DMatrix::<f64>::zeros((n + 1) * nx, n * nu);
    let mut rbar = DMatrix::<f64>::zeros(n * nu, n * nu);
    for i in 0..n {
        qbar.view_mut((i * nx, i * nx), (nx, nx)).copy_from(&c.q);
        nbar.view_mut((i * nx, i * nu), (nx, nu)).copy_from(&c.n);
        rbar.view_mut((i * nu, i * nu), (nu, nu)).copy_from(&c.r);
    }
    qbar.view_mut((n * nx, n * nx), (nx, nx))
        .copy_from(&rhcd::assemble::design(&cfg).unwrap().p);
    let h = gamma.transpose() * &qbar * &gamma
        + gamma.transpose() * &nbar
        + nbar.transpose() * &gamma
        + &rbar;
    let x0d = DVector::from_column_slice(x0().as_slice());
    let g = gamma.transpose() * &qbar * &phi * &x0d + nbar.transpose() * &phi * &x0d;
    let u = h.cholesky().unwrap().solve(&(-g));
    for i in 0..n {
        for j in 0..nu {
            let (ours, theirs) = (sol.u[i][j], u[i * nu + j]);
            assert!(
                (ours - theirs).abs() <= 1e-9 * (1.0 + theirs.abs()),
                "u[{i}][{j}] {ours} vs {theirs}"
            );
        }
    }
}

#[test]
fn costates_satisfy_stationarity_and_the_value_is_half_x0_s0_x0() {
    let cfg = paper();
    let prob = problem(0.05, 100, rhcd::assemble::design(&cfg).unwrap().p);
    let sol = solve(&prob, &x0());
    let scale = sol.lambda[0].amax();
    assert!(sol.stationarity_residual(&prob) <= 1e-10 * scale);
    // For LQ, J*(x₀) = ½ x₀ᵀS₀x₀ with S the sweep's Riccati matrices (S = Vₓₓ).
    let solver = RiccatiSolver::new(&prob).unwrap();
    let s0 = solver.gains().s[0];
    let value = 0.5 * (x0().transpose() * s0 * x0())[(0, 0)];
    let j = sol.cost(&prob);
    assert!(
        (value - j).abs() <= 1e-10 * j,
        "½x₀ᵀS₀x₀ = {value}, J = {j}"
    );
}

#[test]
fn first_input_converges_to_the_continuous_lqr_closed_form() {
    // docs/design.md (terminal cost): with P from the CARE the continuous optimum is the LQR
    // law u = −(p + √3 ṗ) per axis: u*(0) = [−6 − 2√3, −5 + 4√3].
    let s3 = 3f64.sqrt();
    let want = SVector::<f64, 2>::from([-6.0 - 2.0 * s3, -5.0 + 4.0 * s3]);
    let m = DoubleIntegrator;
    let care = terminal::care(&m.a(), &m.b(), &SMatrix::identity(), &SMatrix::identity()).unwrap();
    let err = |step: f64| {
        let steps = (5.0 / step).round() as usize;
        let sol = solve(&problem(step, steps, care), &x0());
        (sol.u[0] - want).amax()
    };
    let (e1, e2, e3) = (err(0.02), err(0.01), err(0.005));
    // Zero-order hold is first-order accurate in Δ: halving Δ halves the error.
    assert!(e3 < 0.05, "error at Δ = 0.005: {e3}");
    assert!(
        (1.8..2.2).contains(&(e1 / e2)) && (1.8..2.2).contains(&(e2 / e3)),
        "{e1} {e2} {e3}"
    );
}
