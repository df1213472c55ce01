//! The robot publishing its odometry at 50 Hz, as diff_drive_controller
//! does, with `ros2.state_rate = 50` declared: the daemon takes every
//! state, never trips (a state is stale only after 60 ms), the verdict
//! names no stale sample, and the robot reaches its goal.

use super::robot::{Robot, RobotSpec};
use super::{RT_LOCK, point};
use crate::common::repo_file;
use rhcd::rt::{RunOptions, run};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

#[test]
fn a_fifty_hertz_odometry_declared_as_such_drives_without_a_trip() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let file = "config/ros2_kinematic.toml";
    let text = std::fs::read_to_string(repo_file(file)).unwrap();
    assert!(text.contains("[ros2]"));
    let text = text.replacen("[ros2]", "[ros2]\nstate_rate = 50.0", 1);
    let mut cfg = rhcd::config::Config::parse(&text, file, &Default::default()).unwrap();
    assert_eq!(cfg.safety.max_sample_age, 60);
    // A domain of this test's own.
    cfg.ros2.as_mut().unwrap().domain_id = 45;
    let robot = Robot::start(RobotSpec {
        domain: 45,
        x0: [-0.5, 0.2, 0.3],
        seconds: 6.5,
        goals: vec![(2.0, [0.0, -0.5])],
        publish_every: 20,
    });
    let opts = RunOptions {
        duration: Some(6.0),
        ..RunOptions::default()
    };
    let s = run(&cfg, &opts, Arc::new(AtomicBool::new(false))).expect("the run");
    let seen = robot.join();
    assert_eq!(s.safety_trips, 0, "{s:?}");
    assert_eq!(s.stale_samples, 0, "{s:?}");
    assert!(
        !s.verdict().to_string().contains("stale"),
        "{}",
        s.verdict()
    );
    assert!((45.0..=51.0).contains(&s.state_rate_hz), "{s:?}");
    // 6 s of control at 50 Hz: some 300 states.
    assert!(s.ros2_messages_in >= 280, "{s:?}");
    let (px, py) = point(seen.path.last().unwrap());
    let miss = px.hypot(py + 0.5);
    assert!(
        miss < 0.05,
        "the point ended {miss:.3} m from the goal (0, -0.5)"
    );
}
