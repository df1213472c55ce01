//! Errors about times name their unit, and a time far beyond what the key
//! plausibly holds is refused as the slip it most likely is: milliseconds
//! written where seconds are read.

use super::*;
use crate::config::limits::{MAX_GRID_STEP, MAX_HORIZON};

/// `MINIMAL` with the grid's three times replaced.
fn grid(horizon: f64, step: f64, h: f64) -> Result<Config, ConfigError> {
    parse(
        &MINIMAL
            .replacen("horizon = 5.0", &format!("horizon = {horizon:?}"), 1)
            .replacen("step = 0.05", &format!("step = {step:?}"), 1)
            .replacen(
                "sampling_period = 0.5",
                &format!("sampling_period = {h:?}"),
                1,
            ),
    )
}

#[test]
fn a_horizon_in_milliseconds_is_refused_as_one() {
    // 5000 at Δ = 0.05 would need 561 MiB of plans: the unit is said first.
    refused(
        edited("horizon = 5.0", "horizon = 5000.0"),
        &[
            "ocp.horizon = 5000: ",
            "5000 s is a long horizon (at most 100 s)",
            "times are in seconds (did you mean 5?)",
        ],
    );
    // 500 ran silently as 500 s; it is refused too.
    refused(
        edited("horizon = 5.0", "horizon = 500.0"),
        &["ocp.horizon = 500: ", "500 s", "(did you mean 0.5?)"],
    );
    // Just past the bound: refused, naming key, value and unit.
    refused(
        grid(MAX_HORIZON + 0.05, 0.05, 0.5),
        &["ocp.horizon = 100.05: 100.05 s is a long horizon (at most 100 s)"],
    );
    // No guess when a thousandth is still too long.
    let err = edited("horizon = 5.0", "horizon = 1e300")
        .unwrap_err()
        .to_string();
    assert!(err.contains("1.00000e300 s is a long horizon"), "{err}");
    assert!(err.ends_with("; times are in seconds"), "{err}");
    // At the bound: accepted.
    assert_eq!(
        grid(MAX_HORIZON, 0.05, 0.5).unwrap().grid.horizon,
        MAX_HORIZON
    );
}

#[test]
fn a_grid_step_in_milliseconds_is_refused_as_one() {
    refused(
        grid(100.0, 50.0, 50.0),
        &[
            "ocp.step = 50: ",
            "50 s is a long grid step (at most 10 s)",
            "(did you mean 0.05?)",
        ],
    );
    refused(
        grid(100.0, MAX_GRID_STEP + 0.01, 20.0),
        &["ocp.step = 10.01: 10.01 s is a long grid step (at most 10 s)"],
    );
    assert_eq!(
        grid(20.0, MAX_GRID_STEP, 10.0).unwrap().grid.grid_step,
        MAX_GRID_STEP
    );
    // Within its bound but longer than the horizon: both in seconds.
    refused(
        grid(5.0, 6.0, 6.0),
        &["ocp.step = 6 s: must not exceed ocp.horizon = 5 s"],
    );
}

#[test]
fn comparisons_of_times_name_the_unit_of_both() {
    refused(
        edited("sampling_period = 0.5", "sampling_period = 500.0"),
        &[
            "control.sampling_period = 500 s: must not exceed ocp.horizon = 5 s; times are in seconds (did you mean 0.5?)",
        ],
    );
    // Just past the horizon: no guess (a slip of units is 1000 times, not 1.2).
    let err = grid(5.0, 0.05, 6.0).unwrap_err().to_string();
    assert!(
        err.ends_with("control.sampling_period = 6 s: must not exceed ocp.horizon = 5 s"),
        "{err}"
    );
    // At the horizon: accepted.
    assert!(grid(5.0, 0.05, 5.0).is_ok());
    refused(
        edited("sampling_period = 0.5", "sampling_period = 0.52"),
        &["control.sampling_period = 0.52 s: must be a whole multiple of ocp.step = 0.05 s"],
    );
    refused(
        edited("[control]", "[control]\ntick = 0.003"),
        &["ocp.step = 0.05 s: must be a whole multiple of control.tick = 0.003 s"],
    );
    refused(
        with("[faults]\nstart = 3.0\nstop = 1.0"),
        &["faults.stop = 1 s: must not be before faults.start = 3 s"],
    );
}

#[test]
fn a_time_range_in_seconds_guesses_milliseconds_past_its_end() {
    refused(
        edited("[control]", "[control]\ntick = 1.0"),
        &[
            "control.tick = 1: must be between 0.00005 and 0.1 s; times are in seconds (did you mean 0.001?)",
        ],
    );
    refused(
        with("[safety]\nmax_sample_age = 20.0"),
        &[
            "safety.max_sample_age = 20: must be between 0.001 and 10 s; times are in seconds (did you mean 0.02?)",
        ],
    );
    // At the end: accepted; below it, no guess.
    assert!(with("[safety]\nmax_sample_age = 10.0").is_ok());
    let err = with("[safety]\nmax_sample_age = 0.0001")
        .unwrap_err()
        .to_string();
    assert!(err.ends_with("must be between 0.001 and 10 s"), "{err}");
    refused(
        with("[simulation]\nduration = -1.0"),
        &["simulation.duration = -1: must be a positive number of seconds"],
    );
}

#[test]
fn a_lone_waypoint_needs_no_dwell_but_two_do() {
    let cfg = with("[reference]\nwaypoints = [[3.0, 1.0]]").unwrap();
    assert_eq!(cfg.reference.waypoints().len(), 1);
    assert!(cfg.reference.dwell() > 0.0);
    // Given anyway, it is checked like any dwell.
    assert_eq!(
        with("[reference]\nwaypoints = [[3.0, 1.0]]\ndwell = 2.0")
            .unwrap()
            .reference
            .dwell(),
        2.0
    );
    refused(
        with("[reference]\nwaypoints = [[3.0, 1.0]]\ndwell = -2.0"),
        &["reference.dwell = -2", "positive number of seconds"],
    );
    refused(
        with("[reference]\nwaypoints = [[1.0, 2.0], [3.0, 1.0]]"),
        &[
            "reference.dwell = (missing)",
            "required with two or more reference.waypoints",
        ],
    );
}

/// A time written with its unit is not a number: the message says times are
/// numbers of seconds, with the number meant, at every key that holds one.
#[test]
fn a_time_with_its_unit_is_refused_with_the_number_of_seconds_meant() {
    assert_eq!(
        edited("sampling_period = 0.5", "sampling_period = \"20ms\"")
            .unwrap_err()
            .to_string(),
        "test.toml:17:19: control.sampling_period: invalid type: string \"20ms\", expected a number of seconds (did you mean 0.02?)"
    );
    refused(
        with("[safety]\nmax_sample_age = \"10 ms\""),
        &[
            "safety.max_sample_age",
            "expected a number of seconds (did you mean 0.01?)",
        ],
    );
    refused(
        with("[reference]\nwaypoints = [[1.0, 0.0]]\ndwell = true"),
        &["reference.dwell", "expected a number of seconds, e.g. 0.5"],
    );
}
