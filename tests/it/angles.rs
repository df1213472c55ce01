//! States that are angles are the pose they are, whatever turn they read:
//! a cart-pole standing upright at θ = 2π (or −2π, 4π) is upright, and a
//! base whose heading has counted a turn drives as if it had not. Before,
//! the cost weighed θ − 0 and swung the pole a whole turn back (1.43 m of
//! cart travel at the 80 N bound in the 2 s of config/cartpole.toml).

use crate::common::repo_file;
use rhcd::config::{Config, raw::Overrides};
use rhcd::control::Strategy;
use rhcd::sim::{self, SimOptions, Trace};
use std::f64::consts::TAU;

/// The shipped config `name` starting from `initial_state` under `strategy`.
fn from(name: &str, initial_state: &str, strategy: Strategy) -> Config {
    let text = std::fs::read_to_string(repo_file(&format!("config/{name}.toml"))).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("initial_state = "))
        .unwrap();
    let text = text.replace(line, &format!("initial_state = {initial_state}"));
    let overrides = Overrides {
        strategy: Some(strategy),
        duration: None,
    };
    Config::parse(&text, name, &overrides).unwrap()
}

fn run(cfg: &Config) -> Trace {
    let run = sim::run(cfg, &SimOptions::default()).unwrap();
    assert_eq!(run.optimizer_failures, 0);
    assert!(run.fatal_trip().is_none());
    run.trace
}

fn largest(t: &Trace, column: &str) -> f64 {
    t.column(column)
        .unwrap()
        .iter()
        .fold(0.0, |m, v| v.abs().max(m))
}

/// Upright is an equilibrium: the only push off it is sin(2πk)'s rounding
/// (2.4e-16 per turn), so the cart moves by picometres, and the pole's
/// angle stays on its turn. Both corrections (the propagated δx of
/// `modified`, the per-tick δx of `feedback`) take the sample a turn away
/// from the plan's x* as the same pose.
#[test]
fn a_cart_pole_upright_a_whole_number_of_turns_away_stays_upright_with_the_cart_still() {
    for strategy in [Strategy::Modified, Strategy::Feedback] {
        for theta in [TAU, -TAU, 2.0 * TAU] {
            let t = run(&from(
                "cartpole",
                &format!("[0.0, {theta:?}, 0.0, 0.0]"),
                strategy,
            ));
            let (travel, force) = (largest(&t, "p"), largest(&t, "F"));
            assert!(
                travel < 1e-9,
                "{strategy} at {theta}: the cart went {travel} m"
            );
            assert!(force < 1e-9, "{strategy} at {theta}: pushed with {force} N");
            let last = t.row(t.len() - 1)[2];
            assert!(
                (last - theta).abs() < 1e-9,
                "{strategy} at {theta}: ends at {last}"
            );
        }
    }
}

/// A pole 0.1 rad past upright on its second turn is caught exactly as one
/// 0.1 rad past upright (the same run to rounding, its θ a turn on).
#[test]
fn a_pole_tipped_a_turn_on_is_caught_as_it_is_on_the_first() {
    let first = run(&from(
        "cartpole",
        "[0.0, 0.1, 0.0, 0.0]",
        Strategy::Modified,
    ));
    let on = run(&from(
        "cartpole",
        &format!("[0.0, {:?}, 0.0, 0.0]", TAU + 0.1),
        Strategy::Modified,
    ));
    // It is caught: the cart moves (0.16 m, 62 N at most) and comes back.
    assert!(largest(&first, "p") > 0.1 && largest(&first, "F") > 50.0);
    for i in 0..first.len() {
        let (a, b) = (first.row(i), on.row(i));
        for (c, name) in [(1, "p"), (3, "v"), (4, "omega"), (5, "F")] {
            assert!(
                (a[c] - b[c]).abs() < 1e-9,
                "{name} at row {i}: {} vs {}",
                a[c],
                b[c]
            );
        }
        assert!((b[2] - a[2] - TAU).abs() < 1e-9, "theta at row {i}");
    }
}

/// The kinematic base with its heading a turn on (2π + 0.1) drives the
/// point ahead of its axle to the first set point (1, 1) as with 0.1.
#[test]
fn a_base_whose_heading_counts_a_turn_drives_to_its_set_point_as_without() {
    let first = run(&from(
        "kinematic_unicycle",
        "[-2.0, 1.0, 0.1]",
        Strategy::Modified,
    ));
    let on = run(&from(
        "kinematic_unicycle",
        &format!("[-2.0, 1.0, {:?}]", TAU + 0.1),
        Strategy::Modified,
    ));
    for i in 0..first.len() {
        let (a, b) = (first.row(i), on.row(i));
        for c in [1, 2, 4, 5] {
            assert!(
                (a[c] - b[c]).abs() < 1e-9,
                "column {c} at row {i}: {} vs {}",
                a[c],
                b[c]
            );
        }
    }
    // At the end of the first 6 s dwell the point 0.25 m ahead is home.
    let r = on.row(5_999);
    let (x, y) = (r[1] + 0.25 * r[3].cos(), r[2] + 0.25 * r[3].sin());
    let miss = ((x - 1.0).powi(2) + (y - 1.0).powi(2)).sqrt();
    assert!(miss < 0.01, "the point is {miss} m from (1, 1)");
}
