//! The unicycle plant, read in output coordinates, is the eq. 22 plant.

use crate::common::*;
use rhcd::control::Strategy;

fn gap(tick: &str) -> f64 {
    let edit = |rel: &str| {
        let text = std::fs::read_to_string(repo_file(rel)).unwrap();
        let text = text.replace("tick = 0.001", tick);
        rhcd::config::Config::parse(&text, rel, &Default::default()).unwrap()
    };
    let di = simulate(&edit("config/paper.toml"), Strategy::Modified);
    let uni = simulate(&edit("config/unicycle.toml"), Strategy::Modified);
    max_state_difference(&di.trace, &uni.trace, &STATES)
}

#[test]
fn unicycle_in_output_coordinates_follows_the_double_integrator_plant() {
    // The only difference is F and τ being held over a tick while θ, v, ω
    // move (eq. 21 is exact at the tick's start): a first-order error in the tick.
    let (coarse, fine) = (gap("tick = 0.001"), gap("tick = 0.0005"));
    assert!(coarse < 1e-2, "max gap at 1 ms: {coarse}");
    let order = coarse / fine;
    assert!(
        (1.7..2.3).contains(&order),
        "gap {coarse} at 1 ms, {fine} at 0.5 ms"
    );
}

#[test]
fn on_the_unicycle_plant_unmodified_keeps_oscillating_where_modified_settles() {
    // The paper's criterion (unmodified keeps oscillating, modified settles:
    // paper_claims.rs) on the full robot, driven through the feedback
    // linearization instead of being the double integrator.
    let cfg = load("config/unicycle.toml");
    let unmodified = simulate(&cfg, Strategy::Unmodified);
    let modified = simulate(&cfg, Strategy::Modified);
    assert!(modified.cost < unmodified.cost);
    for c in ["x2", "x4"] {
        let (u, m) = (
            rhcd::score::tail_max(&unmodified.trace, c, 5.0).unwrap(),
            rhcd::score::tail_max(&modified.trace, c, 5.0).unwrap(),
        );
        assert!(u >= 10.0 * m, "{c}: unmodified {u}, modified {m}");
    }
}
