//! The cart-pole swing-up of config/cartpole.toml against acados on the same
//! problem. The peer's numbers are in tests/data/peer_cartpole.json, made by
//! `scripts/peer_cartpole.sh` (acados SQP converged to 1e-8 and SQP_RTI, and
//! IPOPT through CasADi, on the same RK4 OCP, in closed loop with a plant
//! integrated by RK4 at 1 ms): nothing there comes from rhcd.

use crate::common::{load, repo_file};
use nalgebra::{SMatrix, SVector};
use rhcd::config::{Config, ModelKind};
use rhcd::control::Strategy;
use rhcd::model::{Auto, CartPole};
use rhcd::ocp::{
    ColdStarts, DdpSettings, DdpSolver, InputBounds, ModelCost, Problem, Rk4, Solution,
    SolveReport, Solver, TerminalWeight,
};
use rhcd::sim::{self, SimOptions, SimReport};
use serde_json::Value;
use std::sync::Arc;

fn peer() -> Value {
    let text = std::fs::read_to_string(repo_file("tests/data/peer_cartpole.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Q and R of config/cartpole.toml.
const Q: [f64; 4] = [1e3, 1e3, 1e-2, 1e-2];
const R: f64 = 1e-2;

/// The comparison cost of the peer script, at the 0.02 s samples:
/// Σₖ Δ (xₖᵀQxₖ + uₖᵀRuₖ) + x₁₀₀ᵀQx₁₀₀, uₖ the input applied at tₖ.
fn sampled_cost(run: &SimReport) -> f64 {
    let trace = &run.trace;
    let names = trace.names();
    assert_eq!(&names[..6], ["t", "p", "theta", "v", "omega", "F"]);
    let quad = |x: &[f64]| (0..4).map(|i| Q[i] * x[i] * x[i]).sum::<f64>();
    let stages: f64 = (0..100)
        .map(|k| {
            let row = trace.row(k * 20);
            0.02 * (quad(&row[1..5]) + R * row[5] * row[5])
        })
        .sum();
    let last: Vec<f64> = run.final_state.iter().map(|(_, v)| *v).collect();
    stages + quad(&last)
}

/// max |θ| over the last 0.5 s.
fn theta_tail(run: &SimReport) -> f64 {
    (1500..run.trace.len())
        .map(|i| run.trace.row(i)[2].abs())
        .fold(0.0, f64::max)
}

fn run(cfg: &Config, strategy: Strategy) -> SimReport {
    sim::run(&cfg.with_strategy(strategy), &SimOptions::default()).unwrap()
}

fn heavy() -> Config {
    let mut cfg = load("config/cartpole.toml");
    match &mut cfg.model {
        ModelKind::Named(spec) => spec.plant[0] = 1.1,
        _ => unreachable!("a named model"),
    }
    cfg
}

/// From the acados x₀ the cold solve is one start, the fallback law's (29
/// iterations; 75 when the held states ran after it every time), against
/// Crocoddyl's BoxFDDP's 28 from the held states (`scripts/peer_ddp.sh`).
#[test]
fn the_cold_solve_reaches_the_acados_and_ipopt_optimum_in_at_most_40_iterations() {
    let best = peer()["open_loop"]["best_cost"].as_f64().unwrap();
    let s = rhcd::solve::run(&load("config/cartpole.toml")).unwrap();
    assert!(
        (s.cost - best).abs() <= 1e-3 * best,
        "rhcd {} against the peers' {best}",
        s.cost
    );
    assert!(s.converged);
    assert!(s.iterations <= 40, "{} iterations", s.iterations);
}

#[test]
fn with_a_perfect_model_modified_recovers_the_zero_delay_closed_loop() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let p = &peer()["closed_loop"]["perfect"];
    let cost = |name: &str| p[name]["cost"].as_f64().unwrap();
    let cfg = load("config/cartpole.toml");
    let ideal = run(&cfg, Strategy::Ideal);
    // Zero delay, converged at every sample: the same closed loop as acados SQP.
    let c = sampled_cost(&ideal);
    assert!((c - cost("sqp_ideal")).abs() <= 1e-3 * c, "ideal {c}");
    // Delayed by one period and corrected: the zero-delay loop with u = 0 on
    // the first interval, within 1 %, and cheaper than acados' RTI.
    let modified = run(&cfg, Strategy::Modified);
    let c = sampled_cost(&modified);
    let reference = cost("sqp_zero_first");
    assert!(
        (c - reference).abs() <= 0.01 * reference,
        "modified {c} vs {reference}"
    );
    assert!(c < cost("rti"), "modified {c} vs RTI {}", cost("rti"));
    assert!(theta_tail(&modified) <= 0.1);
    assert_eq!(modified.optimizer_failures, 0);
}

#[test]
fn with_a_heavier_cart_modified_swings_up_and_holds() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let p = &peer()["closed_loop"]["heavy_cart"];
    let cost = |name: &str| p[name]["cost"].as_f64().unwrap();
    let cfg = heavy();
    let modified = run(&cfg, Strategy::Modified);
    assert!(
        theta_tail(&modified) <= 0.1,
        "|theta| {}",
        theta_tail(&modified)
    );
    let c = sampled_cost(&modified);
    // Between the zero-delay loop from t0 (the best a sample-and-hold
    // controller does on this plant) and 2 % above the zero-delay loop with
    // u = 0 on the first interval: the NE correction, applied every tick,
    // may beat that reference, but not the loop that starts at once.
    assert!(c >= cost("sqp_ideal"), "modified {c}");
    assert!(c <= 1.02 * cost("sqp_zero_first"), "modified {c}");
    // Without the correction the same plant costs more.
    let unmodified = sampled_cost(&run(&cfg, Strategy::Unmodified));
    assert!(unmodified > c, "unmodified {unmodified} vs modified {c}");
}

#[test]
fn figures_draws_each_state_of_a_named_model_and_tabulates_their_tails() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let dir = std::env::temp_dir().join(format!("rhcd-cartpole-figures-{}", std::process::id()));
    let out = crate::common::rhcd(&[
        "figures",
        "--config",
        repo_file("config/cartpole.toml").to_str().unwrap(),
        "--out-dir",
        dir.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    for name in ["fig2_p", "fig3_theta", "fig4_v", "fig5_omega"] {
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{name}");
    }
    // Every strategy holds the pole over the last quarter of the run.
    let row = stdout
        .lines()
        .find(|l| l.starts_with("| modified"))
        .unwrap();
    let cells: Vec<f64> = row
        .split('|')
        .filter_map(|c| c.trim().parse().ok())
        .collect();
    assert_eq!(cells.len(), 5, "{row}");
    assert!(
        cells[2] <= 0.1,
        "max |theta| over the last 0.5 s: {}",
        cells[2]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The daemon solves the first request's problem cold before tick 0
/// (`Planner::prime`), so that the first plan, when the fast loop asks for
/// it, is a warm solve: it reaches the optimum a cold solve of the same
/// request reaches, in a few iterations.
#[test]
fn a_primed_planner_solves_the_first_plan_warm_to_the_cold_optimum() {
    use rhcd::control::{FastLoop, Plan};
    let cfg = load("config/cartpole.toml");
    let parts = || rhcd::assemble::named::parts::<rhcd::model::CartPole, 4, 1, 4>(&cfg).unwrap();
    let (mut cold, mut primed) = (parts(), parts());
    let x0 = nalgebra::SVector::from([0.0, std::f64::consts::PI, 0.0, 0.0]);
    let req = FastLoop::new(cold.loop_config.clone()).request(0, x0);

    let first = primed.planner.prime(&req, &|| false).unwrap();
    // Hanging at rest under u = 0 (the first interval's input), the cart-pole
    // is still at x₀ at t₁: the same cold solve as `rhcd solve` of the config.
    assert_eq!(first.iterations, rhcd::solve::run(&cfg).unwrap().iterations);
    let (mut a, mut b) = (Plan::new(&cfg.grid), Plan::new(&cfg.grid));
    let cold_report = cold.planner.plan(&req, &mut a, &|| false).unwrap();
    let warm_report = primed.planner.plan(&req, &mut b, &|| false).unwrap();
    assert!(cold_report.converged && warm_report.converged);
    assert!(
        warm_report.iterations * 10 <= cold_report.iterations,
        "warm {} against cold {} iterations",
        warm_report.iterations,
        cold_report.iterations
    );
    let du = a
        .solution
        .u
        .iter()
        .zip(&b.solution.u)
        .map(|(u, v)| (u - v).amax())
        .fold(0.0, f64::max);
    assert!(du < 1e-3, "the two plans' inputs differ by {du} N");
}

/// A cold solve that its deadline stops short of a KKT point is no plan:
/// the planner refuses it (the fast loop's held plan goes on) and starts
/// its next solve cold again rather than warm from that iterate. (Measured in `simulate`, every fifth solve made cold and
/// stopped after 1 to 3 iterations: adopted, the heavier cart's closed-loop
/// cost rose from 2635.36 to 5775.58 and 6578.00; refused, it stayed at
/// 2635.36.)
#[test]
fn a_cold_solve_stopped_at_its_deadline_is_no_plan_and_the_next_starts_cold() {
    use rhcd::control::{FastLoop, OptimizerError, Plan};
    use std::cell::Cell;
    let cfg = load("config/cartpole.toml");
    let mut parts = rhcd::assemble::named::parts::<rhcd::model::CartPole, 4, 1, 4>(&cfg).unwrap();
    let x0 = nalgebra::SVector::from([0.0, std::f64::consts::PI, 0.0, 0.0]);
    let req = FastLoop::new(parts.loop_config.clone()).request(0, x0);
    let mut plan = Plan::new(&cfg.grid);
    // A deadline that comes after the solver has looked at it `n` times.
    let after = |n: u32| {
        let calls = Cell::new(0);
        move || {
            calls.set(calls.get() + 1);
            calls.get() > n
        }
    };

    let e = parts.planner.plan(&req, &mut plan, &after(3)).unwrap_err();
    assert!(
        matches!(e, OptimizerError::StoppedCold { residual } if residual > 1.0),
        "{e}"
    );
    let again = parts.planner.plan(&req, &mut plan, &|| false).unwrap();
    assert!(again.cold && again.converged, "{again:?}");
    assert_eq!(again.iterations, rhcd::solve::run(&cfg).unwrap().iterations);
}

/// config/cartpole.toml's OCP as a solver of its own, cold from hanging,
/// with a start policy that holds the cart still (u = 0) as its tail law.
fn cold_solve_from_hanging(cold: ColdStarts, max_iterations: usize) -> (SolveReport, f64) {
    let q = SMatrix::<f64, 4, 4>::from_diagonal(&SVector::from([1e3, 1e3, 1e-2, 1e-2]));
    let r = SMatrix::<f64, 1, 1>::new(1e-2);
    let cost = ModelCost::new(
        CartPole::default(),
        q,
        r,
        TerminalWeight::Output(q),
        0.02,
        &SVector::zeros(),
    );
    let bounds = InputBounds {
        lo: SVector::from([-80.0]),
        hi: SVector::from([80.0]),
    };
    let prob = Problem::new(Rk4::new(Auto::new(CartPole::default()), 0.02), cost, 40)
        .with_bounds(Some(bounds));
    let settings = DdpSettings {
        max_iterations,
        gauss_newton: true,
        refine: true,
        cold,
        ..DdpSettings::default()
    };
    let mut solver = DdpSolver::new(40, 0.02, settings)
        .with_tail(Arc::new(|_: &SVector<f64, 4>| SVector::zeros()))
        .with_held_start(SVector::zeros());
    let mut out = Solution::zeros(40, 0.02);
    let x0 = SVector::from([0.0, std::f64::consts::PI, 0.0, 0.0]);
    let report = solver.solve(&prob, &x0, &mut out, &|| false).unwrap();
    (report, out.cost(&prob))
}

/// The tail law's start alone is kept when it ends at a KKT point; when it
/// stops short of one (here at an iteration limit of 5, far too few for a
/// swing-up), the held states run after it, as both always do for a model
/// that declares `BOTH_COLD_STARTS`.
#[test]
fn a_cold_solve_goes_on_from_the_held_states_only_when_the_tail_laws_start_stops_short() {
    let (short, _) = cold_solve_from_hanging(ColdStarts::Tail, 5);
    assert!(!short.converged);
    assert!(short.iterations > 5, "{} iterations", short.iterations);
    let (tail, tail_cost) = cold_solve_from_hanging(ColdStarts::Tail, 200);
    let (both, both_cost) = cold_solve_from_hanging(ColdStarts::TailAndHeld, 200);
    assert!(tail.converged && both.converged);
    assert!(
        tail.iterations < both.iterations,
        "{} against {} iterations",
        tail.iterations,
        both.iterations
    );
    // Both end at the swing-up's optimum (acados' 2045.06, peer_cartpole.json).
    let best = peer()["open_loop"]["best_cost"].as_f64().unwrap();
    for cost in [tail_cost, both_cost] {
        assert!((cost - best).abs() <= 1e-6 * best, "{cost} against {best}");
    }
}
