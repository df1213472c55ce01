//! The safety envelope covers the controller's positions and speeds, not
//! its angles; the initial state, a heading and the waypoints are checked
//! against it when the config is validated.

use crate::common::*;
use rhcd::config::{Config, raw::Overrides};
use rhcd::control::Strategy;
use rhcd::sim::{self, SimOptions};

/// config/external.toml (the unicycle planned directly: x, y, θ, v, ω) with `from` replaced by `to`.
fn external_edited(from: &str, to: &str, extra: &str) -> Result<Config, String> {
    let text = std::fs::read_to_string(repo_file("config/external.toml")).unwrap();
    assert!(text.contains(from), "external.toml has no {from:?}");
    Config::parse(
        &format!("{}\n{extra}\n", text.replace(from, to)),
        "external-edited",
        &Overrides::default(),
    )
    .map_err(|e| e.to_string())
}

/// A heading of 900 rad (about 143 turns) with an envelope of 20: the
/// angle is not counted, so the robot is as much under control as at 0.
#[test]
fn a_heading_of_many_turns_is_inside_the_envelope() {
    let cfg = external_edited(
        "theta0 = 0.0",
        "theta0 = 900.0",
        "[safety]\nmax_state = 20.0",
    )
    .unwrap();
    let mut cfg = cfg;
    cfg.simulation.duration_ticks = 3_000;
    cfg.control.strategy = Strategy::Modified;
    let report = sim::run(&cfg, &SimOptions::default()).unwrap();
    assert_eq!(report.stats.safety_trips, 0, "{:?}", report.stats.last_trip);
    assert_eq!(report.stats.last_trip, None);
    let theta = report
        .final_state
        .iter()
        .find(|(n, _)| *n == "theta")
        .unwrap()
        .1;
    assert!(theta > 800.0, "theta = {theta}");
}

#[test]
fn a_heading_must_be_finite_and_sane() {
    let e = external_edited("theta0 = 0.0", "theta0 = 1e300", "").unwrap_err();
    assert!(
        e.contains("plant.robot.theta0") && e.contains("1000"),
        "{e}"
    );
    assert!(external_edited("theta0 = 0.0", "theta0 = -1000.0", "").is_ok());
    // A named model's angle is bounded too, naming its component.
    let text = std::fs::read_to_string(repo_file("config/cartpole.toml")).unwrap();
    let e = Config::parse(
        &text.replace("3.141592653589793", "1e300"),
        "cartpole",
        &Overrides::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("plant.initial_state[1]") && e.contains("angle"),
        "{e}"
    );
}

/// A waypoint inside the envelope but within its margin of the edge is
/// refused (the robot's overshoot would trip it), naming the margin.
#[test]
fn a_waypoint_keeps_a_margin_from_the_envelopes_edge() {
    let near = "[safety]\nmax_state = 10.0";
    let e =
        external_edited("[[2.0, 0.0], [2.0, 2.0]", "[[9.5, 0.0], [2.0, 2.0]", near).unwrap_err();
    assert!(
        e.contains("reference.waypoints[0]")
            && e.contains("margin of 10%")
            && e.contains("at most 9"),
        "{e}"
    );
    assert!(external_edited("[[2.0, 0.0], [2.0, 2.0]", "[[9.0, 0.0], [2.0, 2.0]", near).is_ok());
    // The initial state is checked on its positions and speeds.
    let e = external_edited(
        "initial_state = [0.0, 0.0, 0.0, 0.0]",
        "initial_state = [10.0, 0.0, 0.0, 0.0]",
        near,
    )
    .unwrap_err();
    assert!(
        e.contains("plant.initial_state") && e.contains("max_state = 10"),
        "{e}"
    );
}
