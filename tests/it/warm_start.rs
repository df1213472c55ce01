//! A warm solve that fails drops the previous solution and the solve starts
//! again cold, so one failure does not seed the next. Kept, the previous
//! solution grew one sampling period staler at each failure while each warm
//! start shifted it by one, and over a long run one failure seeded a run of
//! them (`long_run` measures it over 6000 s of config/external.toml). Here
//! the failure is made on purpose: the previous solution is replaced by one
//! no warm start can descend from (every input NaN), on the solver that
//! config/external.toml's daemon plans with.

use crate::common::*;
use nalgebra::SVector;
use rhcd::assemble::unicycle::{UnicycleProblem, fine_solver, problem};
use rhcd::ocp::{DdpSolver, Discretization, Solution, Solver};

struct Setup {
    problem: UnicycleProblem,
    solver: DdpSolver<5, 2>,
    /// Grid steps in one sampling period: what each warm start shifts by.
    shift: usize,
}

fn setup() -> Setup {
    let cfg = load("config/external.toml");
    let design = rhcd::assemble::design(&cfg).unwrap();
    Setup {
        problem: problem(&cfg, &design),
        solver: fine_solver(&cfg, &design),
        shift: cfg.grid.steps_per_interval(),
    }
}

/// The robot 2 m short of its set point, at rest (the solver's coordinates
/// are relative to the set point).
fn x0() -> SVector<f64, 5> {
    SVector::from([-2.0, 0.0, 0.0, 0.0, 0.0])
}

/// A previous solution no solve can start from.
fn poisoned(s: &Setup) -> Solution<5, 2> {
    let mut sol: Solution<5, 2> = Solution::zeros(s.problem.steps, s.problem.dynamics.dt());
    sol.u.iter_mut().for_each(|u| u.fill(f64::NAN));
    sol
}

#[test]
fn a_failed_warm_solve_starts_again_cold_in_the_same_solve() {
    let mut s = setup();
    let mut sol = Solution::zeros(s.problem.steps, s.problem.dynamics.dt());
    let first = s.solver.solve(&s.problem, &x0(), &mut sol, &|| false);
    assert!(first.is_ok_and(|r| r.cold && r.converged));
    // One period on, along the plan: a warm solve, as every plan after the
    // first.
    let x1 = sol.x[s.shift];
    let warm = s
        .solver
        .solve(&s.problem, &x1, &mut sol, &|| false)
        .unwrap();
    assert!(!warm.cold && warm.converged, "{warm:?}");
    let x2 = sol.x[s.shift];

    s.solver.set_previous(&poisoned(&s));
    assert!(s.solver.is_warm());
    let report = s
        .solver
        .solve(&s.problem, &x2, &mut sol, &|| false)
        .expect("the solve starts again cold after its warm start fails");
    assert!(report.cold && report.converged, "{report:?}");
    // The same plan as a solver that never had a previous solution: the
    // cold solve from x2 of a fresh one.
    let mut fresh = setup();
    let mut alone = Solution::zeros(fresh.problem.steps, fresh.problem.dynamics.dt());
    fresh
        .solver
        .solve(&fresh.problem, &x2, &mut alone, &|| false)
        .unwrap();
    let worst = sol
        .u
        .iter()
        .zip(&alone.u)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-9, "max |u - u_fresh| = {worst:e}");
}

/// The state after ten sampling periods along the plans from `x0`, each
/// plan solved at the state its predecessor reached one period on, with the
/// previous solution poisoned before the first solve when `fail`; and
/// whether each solve was cold.
fn ten_periods(fail: bool) -> (SVector<f64, 5>, Vec<bool>) {
    let mut s = setup();
    let mut sol = Solution::zeros(s.problem.steps, s.problem.dynamics.dt());
    s.solver
        .solve(&s.problem, &x0(), &mut sol, &|| false)
        .unwrap();
    let mut x = sol.x[s.shift];
    if fail {
        s.solver.set_previous(&poisoned(&s));
    }
    let mut cold = Vec::new();
    for period in 0..10 {
        let report = s
            .solver
            .solve(&s.problem, &x, &mut sol, &|| false)
            .unwrap_or_else(|e| panic!("period {period} (failure made: {fail}): {e}"));
        assert!(report.converged, "period {period}: {report:?}");
        cold.push(report.cold);
        x = sol.x[s.shift];
    }
    (x, cold)
}

#[test]
fn one_failed_warm_solve_does_not_seed_the_next() {
    // From the failure on, the first solve is cold, each after it warm from
    // the one before, and none fails. With the failed warm start kept, the
    // first failed (Q_uu not positive definite) and left the poisoned
    // solution to seed the next.
    let (x, cold) = ten_periods(true);
    let mut expected = vec![false; 10];
    expected[0] = true;
    assert_eq!(cold, expected);
    // And the plans lead where those of a solver that never failed lead.
    let (x_never, cold_never) = ten_periods(false);
    assert_eq!(cold_never, vec![false; 10]);
    let gap = (x - x_never).amax();
    assert!(gap <= 1e-6, "{x} against {x_never}: {gap:e}");
}
