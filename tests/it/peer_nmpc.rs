//! The nonlinear planner against IPOPT and fatrop on the same OCP: every
//! case stored in tests/data/peer_nmpc*.json (made by `scripts/peer_nmpc.sh`,
//! CasADi's multiple-shooting NLP written from the OCP's definition, each
//! solver from five initial guesses) must be reached by rhcd's cold solve
//! within 0.1 % of the peers' best, at a KKT point: the eight named unicycle
//! cases, 24 unicycle cases drawn at random, and eight cart-pole swing-ups.

use crate::common::*;
use rhcd::assemble::{design, unicycle};
use rhcd::ocp::{KKT_TOLERANCE, Solution};

#[path = "../../benches/support/nmpc_cases.rs"]
pub mod nmpc_cases;

/// The cases of `cases` that rhcd's cold solve misses: above the peers' best
/// by more than 0.1 %, or not at a KKT point. Where it reaches the peers'
/// optimum, u*₀ must be theirs.
fn misses(cases: &[nmpc_cases::Case]) -> Vec<String> {
    let mut misses = Vec::new();
    for case in cases {
        let (name, best) = (&case.name, case.best_cost);
        let s = rhcd::solve::run(&case.config).unwrap();
        eprintln!(
            "{name}: {:.6} / {best:.6} = {:.6}, converged {}, {} iterations, {:.1} ms",
            s.cost,
            s.cost / best,
            s.converged,
            s.iterations,
            s.solve_time_us / 1e3
        );
        if s.cost > best * 1.001 || !s.converged || s.kkt.max() > KKT_TOLERANCE {
            misses.push(format!("{name}: {} against {best} ({:?})", s.cost, s.kkt));
        }
        // The first input agrees where the optimum is the peers' (not where
        // rhcd found a cheaper one).
        if (s.cost - best).abs() <= best * 1e-6 {
            let du =
                s.u0.iter()
                    .zip(&case.best_u0)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
            if du >= 1e-3 {
                misses.push(format!("{name}: u0 {:?} against {:?}", s.u0, case.best_u0));
            }
        }
    }
    misses
}

#[test]
fn cold_solves_reach_the_peers_best_costs_within_a_tenth_of_a_percent() {
    let cases = nmpc_cases::cases();
    assert!(
        cases.len() >= 8,
        "the paper's initial state at N = 100 and 500, with and without bounds, and four more"
    );
    let misses = misses(&cases);
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}

#[test]
fn cold_solves_from_random_unicycle_states_reach_the_peers_best() {
    let cases = nmpc_cases::random_cases();
    assert!(cases.len() >= 24, "six at each N and bounding");
    for (n, bounded) in [(100, false), (100, true), (200, false), (200, true)] {
        let count = cases
            .iter()
            .filter(|c| c.config.grid.steps == n && c.config.constraints.input.is_some() == bounded)
            .count();
        assert!(count >= 6, "N = {n}, bounded {bounded}: {count} cases");
    }
    let misses = misses(&cases);
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}

#[test]
fn cold_solves_of_the_cart_pole_from_around_hanging_reach_the_peers_best() {
    let cases = nmpc_cases::cartpole_cases();
    assert!(cases.len() >= 8);
    // The peers solved the problem rhcd solves only from within half a
    // turn of upright (five of the eight cases).
    let cases: Vec<_> = cases
        .into_iter()
        .filter(nmpc_cases::Case::pole_within_half_a_turn_of_upright)
        .collect();
    assert_eq!(cases.len(), 5);
    let misses = misses(&cases);
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}

/// The same swing-ups take at most 40 iterations: one start within the
/// bounds, the fallback law's (14 to 25 iterations on these five), where
/// the held states after it every time made 44 to 74, and the multi-start
/// that ran unbounded starts first 247 to 524. Crocoddyl's BoxFDDP from the
/// held states alone takes 23 to 64 (`scripts/peer_ddp.sh`) and ends at a
/// poorer optimum in two of them.
#[test]
fn cold_solves_of_the_cart_pole_take_at_most_40_iterations() {
    let slow: Vec<String> = nmpc_cases::cartpole_cases()
        .iter()
        .filter(|case| case.pole_within_half_a_turn_of_upright())
        .map(|case| (&case.name, rhcd::solve::run(&case.config).unwrap()))
        .filter(|(_, s)| s.iterations > 40)
        .map(|(name, s)| format!("{name}: {} iterations", s.iterations))
        .collect();
    assert!(slow.is_empty(), "{}", slow.join("\n"));
}

#[test]
fn the_kkt_gradient_is_the_cost_gradient_by_finite_differences() {
    // ∂J/∂uᵢ from the costates (the stationarity residual of an unbounded
    // problem at a point that is not optimal) against central differences
    // of the rolled-out cost.
    let cfg = load("config/unicycle-nonlinear.toml");
    let prob = unicycle::problem(&cfg, &design(&cfg).unwrap());
    let mut sol = Solution::zeros(prob.steps, 0.05);
    sol.x[0] = prob
        .cost
        .model
        .from_output(&nalgebra::Vector4::new(6.0, 2.0, 5.0, -4.0), -1.1);
    for (i, u) in sol.u.iter_mut().enumerate() {
        *u = nalgebra::Vector2::new((i as f64 * 0.3).sin(), 0.2 * (i as f64 * 0.1).cos());
    }
    sol.roll_out(&prob);
    sol.fill_costates(&prob);
    let analytic = sol.kkt(&prob).stationarity;
    let h = 1e-6;
    let mut fd: f64 = 0.0;
    for i in 0..prob.steps {
        for j in 0..2 {
            let mut plus = sol.clone();
            plus.u[i][j] += h;
            plus.roll_out(&prob);
            let mut minus = sol.clone();
            minus.u[i][j] -= h;
            minus.roll_out(&prob);
            fd = fd.max(((plus.cost(&prob) - minus.cost(&prob)) / (2.0 * h)).abs());
        }
    }
    assert!(analytic > 1.0, "a point far from the optimum: {analytic}");
    assert!(
        (analytic - fd).abs() <= 1e-6 * fd,
        "costates {analytic}, differences {fd}"
    );
}

#[test]
fn solve_prints_exactly_its_keys_and_writes_the_whole_plan() {
    let dir = std::env::temp_dir().join(format!("rhcd-solve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("plan.csv");
    let out = rhcd(&[
        "solve",
        "--config",
        repo_file("config/unicycle-constrained.toml")
            .to_str()
            .unwrap(),
        "--format",
        "json",
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{out:?}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The time is given to 0.1 µs as in the text form, with no float noise
    // (1823.4000000000001) in the JSON text.
    let json = String::from_utf8(out.stdout.clone()).unwrap();
    let time = json.split("\"solve_time_us\":").nth(1).unwrap();
    let time = &time[..time.find([',', '}']).unwrap()];
    assert!(
        time.split('.').nth(1).is_none_or(|d| d.len() == 1),
        "solve_time_us {time}"
    );
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "constraint_violation",
            "converged",
            "cost",
            "iterations",
            "kkt_complementarity",
            "kkt_constraints",
            "kkt_defect",
            "kkt_state_bounds",
            "kkt_stationarity",
            "solve_time_us",
            "state_violation",
            "u0"
        ]
    );
    // The peers' best at N = 100 with these bounds is 94.952211.
    let cost = v["cost"].as_f64().unwrap();
    assert!(cost <= 94.952211 * 1.001, "{cost}");
    assert_eq!(v["converged"], true);
    assert_eq!(v["u0"].as_array().unwrap().len(), 2);
    let text = std::fs::read_to_string(&plan).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x,y,theta,v,omega,F,tau,x1,x2,x3,x4"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 101, "N + 1 grid nodes");
    assert!(rows.iter().all(|r| r.len() == 12));
    // Its inputs obey the bounds, and the first is u0.
    for r in &rows[..100] {
        let (f, tau): (f64, f64) = (r[6].parse().unwrap(), r[7].parse().unwrap());
        assert!(f.abs() <= 4.0 + 1e-9 && tau.abs() <= 1.0 + 1e-9);
    }
    assert_eq!(
        rows[0][6].parse::<f64>().unwrap(),
        v["u0"][0].as_f64().unwrap()
    );
    // The text form carries the same keys, one a line.
    let out = rhcd(&[
        "solve",
        "--config",
        repo_file("config/paper.toml").to_str().unwrap(),
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    let keys: Vec<&str> = text.lines().map(|l| l.split(' ').next().unwrap()).collect();
    assert_eq!(
        keys,
        [
            "cost",
            "iterations",
            "converged",
            "kkt_stationarity",
            "kkt_defect",
            "kkt_complementarity",
            "kkt_state_bounds",
            "state_violation",
            "kkt_constraints",
            "constraint_violation",
            "solve_time_us",
            "u0"
        ]
    );
    let _ = std::fs::remove_dir_all(dir);
}
