//! The DDP solver: against the exact LQ solution, and the NE correction on the
//! unicycle against full re-solves.

use crate::common::*;
use nalgebra::{SMatrix, SVector, Vector4};
use rhcd::model::{Unicycle, UnicycleParams};
use rhcd::ne::{Gains, correction, sweep};
use rhcd::ocp::{
    DdpSettings, DdpSolver, Discretization, InputBounds, OutputCost, Problem, RiccatiSolver, Rk4,
    Solution, Solver,
};

fn tight() -> DdpSettings {
    DdpSettings {
        max_iterations: 200,
        tolerance: 1e-18,
        warm_shift: None,
        ..Default::default()
    }
}

#[test]
fn ddp_matches_the_exact_lq_solution_on_the_linear_model() {
    let prob = rhcd::assemble::paper::problem(&paper(), &rhcd::assemble::design(&paper()).unwrap());
    let x0 = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);
    let mut exact = Solution::zeros(prob.steps, prob.dynamics.dt());
    RiccatiSolver::new(&prob)
        .unwrap()
        .solve(&prob, &x0, &mut exact, &|| false)
        .unwrap();
    let mut ddp = DdpSolver::new(prob.steps, prob.dynamics.dt(), tight());
    let mut sol = Solution::zeros(prob.steps, prob.dynamics.dt());
    let report = ddp.solve(&prob, &x0, &mut sol, &|| false).unwrap();
    let worst = sol
        .u
        .iter()
        .zip(&exact.u)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-8, "max |u_ddp − u_lq| = {worst:e}");
    // Newton's method on a quadratic: one step, then the convergence check.
    assert!(report.converged && report.iterations <= 3, "{report:?}");
}

fn robot() -> Unicycle {
    Unicycle {
        params: UnicycleParams {
            mass: 4.0,
            inertia: 0.08,
            la: 0.25,
        },
    }
}

/// Problem 1 on the unicycle: the paper's Q = I, P (Chen-Allgöwer) on the
/// output point, R on (F, τ) scaled to weigh the output acceleration.
fn unicycle_problem(bounds: Option<InputBounds<2>>) -> Problem<Rk4<Unicycle>, OutputCost, 5, 2> {
    let cfg = paper();
    let m = robot();
    let (dt, steps) = (cfg.grid.grid_step, cfg.grid.steps);
    let r = SMatrix::<f64, 2, 2>::from_diagonal(&SVector::from([
        1.0 / (m.params.mass * m.params.mass),
        (m.params.la / m.params.inertia).powi(2),
    ]));
    let cost = OutputCost {
        model: m,
        q: cfg.ocp.q,
        r,
        p: rhcd::assemble::design(&cfg).unwrap().p,
        dt,
    };
    Problem::new(Rk4::new(m, dt), cost, steps).with_bounds(bounds)
}

fn x0() -> SVector<f64, 5> {
    robot().from_output(&Vector4::new(6.0, 2.0, 5.0, -4.0), -1.1071487177940904)
}

#[test]
fn ne_correction_on_the_unicycle_is_second_order_accurate() {
    let prob = unicycle_problem(None);
    let mut ddp = DdpSolver::new(prob.steps, prob.dynamics.dt(), tight());
    let mut sol = Solution::zeros(prob.steps, prob.dynamics.dt());
    assert!(
        ddp.solve(&prob, &x0(), &mut sol, &|| false)
            .unwrap()
            .converged
    );
    assert!(
        sol.stationarity_residual(&prob) < 1e-6,
        "{}",
        sol.stationarity_residual(&prob)
    );
    let mut gains = Gains::zeros(prob.steps);
    sweep(&prob, &sol, &mut gains).unwrap();
    let direction = SVector::<f64, 5>::from([0.6, -0.4, 0.3, -0.5, 0.4]);
    let h_steps = 10; // h = 0.5 s of 0.05 s steps: Algorithm 1's interval
    let mut error = |eps: f64| {
        let mut dx = direction * eps;
        let mut resolved = Solution::zeros(prob.steps, prob.dynamics.dt());
        ddp.reset();
        assert!(
            ddp.solve(&prob, &(x0() + dx), &mut resolved, &|| false)
                .unwrap()
                .converged
        );
        let mut worst: f64 = 0.0;
        for i in 0..h_steps {
            let u = sol.u[i] + correction::delta_u(&gains, i, &dx);
            worst = worst.max((u - resolved.u[i]).amax());
            dx = correction::propagate(&gains, i, &dx);
        }
        worst
    };
    let (e1, e2) = (error(0.02), error(0.01));
    let ratio = e1 / e2;
    assert!(
        (3.0..5.0).contains(&ratio),
        "errors {e1:e} at ε, {e2:e} at ε/2: ratio {ratio}"
    );
    // And the correction matters: without it the error is first order and larger.
    let mut plain = Solution::zeros(prob.steps, prob.dynamics.dt());
    ddp.reset();
    ddp.solve(&prob, &(x0() + direction * 0.01), &mut plain, &|| false)
        .unwrap();
    let uncorrected = (plain.u[0] - sol.u[0]).amax();
    assert!(
        uncorrected > 20.0 * e2,
        "uncorrected {uncorrected:e}, corrected {e2:e}"
    );
}

#[test]
fn bounded_solve_stays_in_u_and_zeroes_the_gains_of_clamped_inputs() {
    // The unconstrained optimum from x₀ reaches |F| ≈ 6.9 N and |τ| ≈ 2.3 N·m.
    let bounds = InputBounds {
        lo: SVector::from([-4.0, -1.0]),
        hi: SVector::from([4.0, 1.0]),
    };
    let prob = unicycle_problem(Some(bounds));
    let mut ddp = DdpSolver::new(prob.steps, prob.dynamics.dt(), tight());
    let mut sol = Solution::zeros(prob.steps, prob.dynamics.dt());
    ddp.solve(&prob, &x0(), &mut sol, &|| false).unwrap();
    assert!(sol.u.iter().all(|u| bounds.contains(u, 1e-12)));
    let mut gains = Gains::zeros(prob.steps);
    sweep(&prob, &sol, &mut gains).unwrap();
    let mut clamped = [0; 2];
    for i in 0..prob.steps {
        for (j, active) in bounds.active(&sol.u[i], 1e-9).into_iter().enumerate() {
            if active {
                clamped[j] += 1;
                assert_eq!(
                    gains.k[i].row(j).amax(),
                    0.0,
                    "gain row of clamped input {j}, step {i}"
                );
            } else {
                assert!(
                    gains.k[i].row(j).amax() > 0.0,
                    "free input {j} at step {i} has a gain"
                );
            }
        }
    }
    assert!(
        clamped[0] > 0 && clamped[1] > 0,
        "both inputs saturate somewhere: {clamped:?}"
    );
    // The constrained optimum costs more than the unconstrained one.
    let free = unicycle_problem(None);
    let mut unc = Solution::zeros(free.steps, free.dynamics.dt());
    DdpSolver::new(free.steps, free.dynamics.dt(), tight())
        .solve(&free, &x0(), &mut unc, &|| false)
        .unwrap();
    assert!(sol.cost(&prob) > unc.cost(&free));
}

#[test]
fn planning_on_the_unicycle_modified_beats_unmodified_and_settles() {
    use rhcd::control::Strategy;
    let cfg = load("config/unicycle-nonlinear.toml");
    let modified = simulate(&cfg, Strategy::Modified);
    let unmodified = simulate(&cfg, Strategy::Unmodified);
    let ideal = ideal_zero_first(&cfg);
    assert!(
        modified.cost < unmodified.cost,
        "{} vs {}",
        modified.cost,
        unmodified.cost
    );
    // No sustained oscillation: over the last 5 s the output point moves no
    // more than under the zero-computation-time controller, which only the
    // disturbance moves. (Whether `unmodified` keeps oscillating on the
    // unicycle depends on the solver's iterates: tails from 0.003 to 1.6 were
    // seen, so it is not asserted.)
    for c in ["x2", "x4"] {
        let (m, i) = (
            rhcd::score::tail_max(&modified.trace, c, 5.0).unwrap(),
            rhcd::score::tail_max(&ideal.trace, c, 5.0).unwrap(),
        );
        assert!(m <= 1.5 * i, "{c}: modified {m}, ideal {i}");
    }
    assert_eq!(modified.optimizer_failures, 0);
}

#[test]
fn constrained_inputs_never_leave_u_in_simulate() {
    use rhcd::control::Strategy;
    let cfg = load("config/unicycle-constrained.toml");
    let b = rhcd::assemble::constraints::Constraints::<5, 2>::of(&cfg)
        .input
        .expect("the config bounds F and tau");
    for s in [
        Strategy::Ideal,
        Strategy::Unmodified,
        Strategy::Modified,
        Strategy::Feedback,
    ] {
        let run = simulate(&cfg, s);
        let (f, tau) = (
            run.trace.column("F").unwrap(),
            run.trace.column("tau").unwrap(),
        );
        let inside = f
            .iter()
            .zip(&tau)
            .all(|(f, t)| b.contains(&SVector::from([*f, *t]), 0.0));
        assert!(inside, "{s}: an input left U");
        // The bounds are active during the first seconds.
        let saturated = f.iter().take(3000).filter(|v| v.abs() >= b.hi[0]).count()
            + tau.iter().take(3000).filter(|v| v.abs() >= b.hi[1]).count();
        assert!(
            saturated > 100,
            "{s}: bounds active early ({saturated} ticks)"
        );
    }
}
