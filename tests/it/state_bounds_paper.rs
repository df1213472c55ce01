//! The paper's two models under state bounds, as every other model takes
//! them: the double integrator with a bound on the output point's speed
//! (its cold solve is checked against Clarabel in `peer.rs`), the direct
//! unicycle with a bound on its turn rate, in closed loop under the paper's
//! disturbance.

use crate::common::{load, repo_file};
use rhcd::config::{Config, raw::Overrides};
use rhcd::sim::{self, SimOptions};

/// `file` with `extra` after its line `after`, and `edits` made.
fn edited(file: &str, after: &str, extra: &str, edits: &[(&str, &str)]) -> Config {
    let mut text = std::fs::read_to_string(repo_file(file)).unwrap();
    for (from, to) in edits
        .iter()
        .chain([&(after, &format!("{after}\n{extra}")[..])])
    {
        assert!(text.contains(from), "{file} has no {from:?}");
        text = text.replace(from, to);
    }
    Config::parse(&text, file, &Overrides::default()).unwrap()
}

/// The smallest value of `column` over the run's trace.
fn smallest(run: &sim::SimReport, column: &str) -> f64 {
    run.trace
        .column(column)
        .unwrap()
        .into_iter()
        .fold(f64::INFINITY, f64::min)
}

/// No disturbance: config/paper.toml's closed loop brakes ṗₓ to −2.78 m/s;
/// with ṗₓ ≥ −1.5 it keeps to −1.5 within 1e-3 and still reaches the set
/// point. Under the paper's disturbance (|g| ≤ b = 0.5) the plans ride on the
/// bound and the push of one sampling period crosses it (0.22 m/s measured);
/// a margin of b·h = 0.25 m/s keeps the speed on its side.
#[test]
fn the_papers_double_integrator_keeps_its_speed_bound() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let calm = [
        ("kind = \"paper\"", "kind = \"none\""),
        ("amplitude = 0.5", ""),
    ];
    let bound = "state_min = [-inf, -1.5, -inf, -inf]";
    let run = |extra: &str, edits: &[(&str, &str)]| {
        let cfg = edited("config/paper.toml", "tick = 0.001", extra, edits);
        sim::run(&cfg, &SimOptions::default()).unwrap()
    };
    let free = run("", &calm);
    assert!(smallest(&free, "x2") < -2.5, "{}", smallest(&free, "x2"));
    let kept = run(bound, &calm);
    let lowest = smallest(&kept, "x2");
    assert!(
        (-1.5 - 1e-3..-1.49).contains(&lowest),
        "x2 fell to {lowest}"
    );
    let end = kept.trace.column("x1").unwrap().last().copied().unwrap();
    assert!(end.abs() < 1e-3, "x1 ends at {end}");
    assert_eq!(kept.optimizer_failures, 0);
    let pushed = run(bound, &[]);
    assert!(pushed.stats.max_state_crossing > 0.1);
    let margin = format!("{bound}\nstate_margin = [0.0, 0.25, 0.0, 0.0]");
    let held = run(&margin, &[]);
    assert_eq!(held.stats.max_state_crossing, 0.0);
    assert!(smallest(&held, "x2") >= -1.5);
}

/// A waypoint of the paper's model beyond a hard bound is refused as a named
/// model's is, naming the state and the bound.
#[test]
fn a_papers_waypoint_beyond_a_hard_bound_is_refused() {
    let cfg = edited(
        "config/paper.toml",
        "tick = 0.001",
        "state_max = [2.0, inf, inf, inf]\n[reference]\nwaypoints = [[1.0, 1.0], [3.0, 1.0]]\ndwell = 5.0",
        &[],
    );
    let e = rhcd::solve::run(&cfg).err().unwrap().to_string();
    assert!(
        e.starts_with("reference.waypoints = [[1.0, 1.0], [3.0, 1.0]]: the set point [3, 1] rests at x1 = 3, beyond its hard bound 2 (control.state_max)"),
        "{e}"
    );
}

/// The direct unicycle (config/unicycle-constrained.toml: |F| ≤ 4, |τ| ≤ 1,
/// the paper's disturbance) turns at up to 3.68 rad/s; with ω ≥ −2.5 rad/s
/// it keeps to that within 1e-3 in closed loop, and its cold solve at
/// N = 500 (on a coarse grid first) meets the bound at a KKT point.
#[test]
fn the_papers_unicycle_keeps_its_turn_rate_bound() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let file = "config/unicycle-constrained.toml";
    let free = sim::run(&load(file), &SimOptions::default()).unwrap();
    assert!(smallest(&free, "omega") < -3.5);
    let bound = "state_min = [-inf, -inf, -inf, -inf, -2.5]";
    let cfg = edited(file, "input_max = [4.0, 1.0]", bound, &[]);
    let run = sim::run(&cfg, &SimOptions::default()).unwrap();
    let lowest = smallest(&run, "omega");
    assert!(lowest >= -2.5 - 1e-3, "omega fell to {lowest}");
    assert!(run.stats.max_state_crossing <= 1e-3);
    assert_eq!(run.optimizer_failures, 0);
    let fine = [("step = 0.05", "step = 0.01")];
    let cold = rhcd::solve::run(&edited(file, "input_max = [4.0, 1.0]", bound, &fine)).unwrap();
    let unbounded = rhcd::solve::run(&edited(file, "input_max = [4.0, 1.0]", "", &fine)).unwrap();
    assert!(
        cold.converged && cold.state_violation <= 1e-4,
        "{:?}",
        cold.kkt
    );
    assert!(cold.cost > unbounded.cost, "the bound is active");
}

/// `simulate` names the state and the time of the largest crossing: from
/// config/paper.toml's start, x4 = −4 m/s beyond a bound of −1, the start
/// itself crosses it by 3 at t = 0, before any plan.
#[test]
fn simulate_names_the_state_and_the_time_of_the_largest_crossing() {
    let _lock = crate::daemon::RT_LOCK.lock();
    let cfg = edited(
        "config/paper.toml",
        "tick = 0.001",
        "state_min = [-inf, -inf, -inf, -1.0]",
        &[],
    );
    let run = sim::run(&cfg, &SimOptions::default()).unwrap();
    let text = rhcd::report::simulation_summary(&cfg, &run, None);
    assert!(
        text.contains("state bounds: largest crossing 3.000000 (x4 at t = 0.000 s, the start;"),
        "{text}"
    );
    assert_eq!(run.stats.max_state_crossing_at, Some((3, 0)));
}
