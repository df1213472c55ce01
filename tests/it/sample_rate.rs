//! A plant that delivers fewer samples than the fast loop has ticks
//! (`plant.state_rate`): the simulator hands the fast loop a sample every
//! 1/rate s, deterministically, so that what the prediction between
//! samples buys is a number of one run, not a timing.
//!
//! The strategy is `feedback`, whose correction reads the state at every
//! tick. `modified` reads it at the interval's start alone, where the
//! simulator's 50 Hz samples (from tick 0, and h = 0.5 s) always have a
//! new one: its cost is the same with or without prediction.

use crate::common::*;
use rhcd::control::Strategy;
use rhcd::sim::{self, SimOptions};

const X0: &str = "initial_state = [6.0, 2.0, 5.0, -4.0]";

/// config/paper.toml (or config/unicycle.toml) at `rate` Hz under
/// `strategy`, simulated, the fast loop predicting between samples unless
/// `hold`.
fn run(file: &str, strategy: Strategy, rate: Option<f64>, hold: bool) -> sim::SimReport {
    let text = std::fs::read_to_string(repo_file(file)).unwrap();
    assert!(text.contains(X0), "{file}");
    let text = match rate {
        Some(r) => text.replacen(X0, &format!("{X0}\nstate_rate = {r:?}"), 1),
        None => text,
    };
    let cfg = rhcd::config::Config::parse(&text, file, &Default::default()).unwrap();
    assert_eq!(cfg.plant.state_rate, rate);
    let opts = SimOptions {
        hold_samples: hold,
        ..SimOptions::default()
    };
    sim::run(&cfg.with_strategy(strategy), &opts).unwrap()
}

/// The costs every tick, at 50 Hz predicting, and at 50 Hz holding each
/// sample, with none of the three runs tripping its safe state.
fn costs(file: &str) -> (f64, f64, f64) {
    let every = run(file, Strategy::Feedback, None, false);
    let predicted = run(file, Strategy::Feedback, Some(50.0), false);
    let held = run(file, Strategy::Feedback, Some(50.0), true);
    for r in [&every, &predicted, &held] {
        assert_eq!(r.stats.safety_trips, 0, "{file}: {:?}", r.stats);
        assert!(r.cost.is_finite());
    }
    (every.cost, predicted.cost, held.cost)
}

#[test]
fn between_fifty_hertz_samples_the_prediction_keeps_the_cost_near_the_every_tick_one() {
    for file in ["config/paper.toml", "config/unicycle.toml"] {
        let (every, predicted, held) = costs(file);
        let (with, without) = ((predicted - every).abs(), (held - every).abs());
        // The held samples cost measurably more than every tick's; the
        // prediction takes at least half of that away.
        assert!(
            without > 1e-4 * every && with < 0.5 * without,
            "{file}: every tick {every}, 50 Hz predicted {predicted} (off by {with}), 50 Hz held {held} (off by {without})"
        );
    }
}

#[test]
fn a_fifty_hertz_plant_reaches_its_set_point_as_the_every_tick_one_does() {
    let every = run("config/paper.toml", Strategy::Modified, None, false);
    let predicted = run("config/paper.toml", Strategy::Modified, Some(50.0), false);
    for (name, v) in &predicted.final_state {
        let e = every.final_state.iter().find(|(n, _)| n == name).unwrap().1;
        assert!((v - e).abs() < 0.05, "{name}: {v} at 50 Hz, {e} every tick");
    }
}
