//! Goals are tried off the link thread: a stream of them, as anyone on the
//! domain can publish, never holds back a state or a command, and a goal
//! whose trial takes seconds does not stall the link.

use super::point;
use super::robot::{Robot, RobotSpec};
use crate::common::*;
use crate::daemon::RT_LOCK;
use rhcd::config::{Config, raw::Overrides};
use rhcd::rt::{RunOptions, run};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// config/ros2_kinematic.toml on `domain`, with each (from, to) edit made
/// and `extra` appended, a summary a second.
fn kinematic(domain: u16, edits: &[(&str, &str)], extra: &str) -> Config {
    let mut text = std::fs::read_to_string(repo_file("config/ros2_kinematic.toml")).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "no {from:?}");
        text = text.replace(from, to);
    }
    let mut cfg = Config::parse(
        &format!("{text}\n{extra}\n"),
        "ros2_kinematic+",
        &Overrides::default(),
    )
    .unwrap();
    cfg.ros2.as_mut().unwrap().domain_id = domain;
    cfg.summary_interval = 1.0;
    cfg
}

#[test]
fn a_stream_of_goals_costs_no_trip_and_the_newest_wins() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let cfg = kinematic(43, &[], "");
    // A goal every 5 ms for 3 s (600), alternating between two points, the
    // last (0, -0.5). Tried on the link thread, each held it for up to a
    // sampling period (100 ms here), 5 times `safety.max_sample_age`.
    let goals: Vec<(f64, [f64; 2])> = (0..600)
        .map(|i| {
            let p = if i % 2 == 1 { [0.0, -0.5] } else { [0.5, -0.5] };
            (1.0 + 0.005 * f64::from(i), p)
        })
        .collect();
    let robot = Robot::start(RobotSpec {
        domain: 43,
        x0: [-0.5, 0.2, 0.3],
        seconds: 6.5,
        goals,
        publish_every: 1,
    });
    let opts = RunOptions {
        duration: Some(6.0),
        ..RunOptions::default()
    };
    let summary = run(&cfg, &opts, Arc::new(AtomicBool::new(false))).expect("the run");
    let seen = robot.join();
    assert_eq!(summary.safety_trips, 0, "{summary:?}");
    assert_eq!(summary.link_losses, 0, "{summary:?}");
    // Every state of the 6 s was taken (1 kHz).
    assert!(summary.ros2_messages_in >= 5_900, "{summary:?}");
    // At most one goal a sampling period was tried: of the 600 (less those
    // DDS dropped, keeping the newest of its depth of one), 3 s / 0.1 s
    // and one were, the others were replaced.
    assert!(
        summary.ros2_goals_superseded >= 400,
        "{} superseded",
        summary.ros2_goals_superseded
    );
    assert_eq!(summary.ros2_rejected, 0, "{summary:?}");
    // The newest goal, sent last, is the one in force, and reached.
    assert_eq!((summary.r_x, summary.r_y), (0.0, -0.5), "{summary:?}");
    let (px, py) = point(seen.path.last().unwrap());
    assert!(px.hypot(py + 0.5) < 0.05, "ended at ({px:.3}, {py:.3})");
}

#[test]
fn a_goal_tried_by_a_slow_solver_does_not_stall_the_link() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    // h = 2 s and a 1.2 s solve: a trial takes up to 2 h + 1 s to answer,
    // beyond the supervisor's 1 s watch on the link thread.
    let cfg = kinematic(
        44,
        &[
            ("sampling_period = 0.1", "sampling_period = 2.0"),
            ("horizon = 2.0", "horizon = 4.0"),
        ],
        "[faults]\nsolver_delay_ms = 1200",
    );
    let robot = Robot::start(RobotSpec {
        domain: 44,
        x0: [-0.5, 0.2, 0.3],
        seconds: 10.5,
        goals: vec![(3.0, [0.0, -0.5])],
        publish_every: 1,
    });
    let opts = RunOptions {
        duration: Some(10.0),
        ..RunOptions::default()
    };
    let summary = run(&cfg, &opts, Arc::new(AtomicBool::new(false)));
    let _ = robot.join();
    let summary = summary.expect("the run ends at its duration, not on a stalled thread");
    assert_eq!(summary.safety_trips, 0, "{summary:?}");
    assert_eq!(summary.last_trip, None, "{summary:?}");
    assert_eq!((summary.r_x, summary.r_y), (0.0, -0.5), "{summary:?}");
}
