//! The daemon as a ROS 2 participant (`docs/ros2.md`), against a robot on
//! its own DDS participant in this process: a kinematic unicycle that
//! publishes `nav_msgs/Odometry` at 1 kHz, drives by the
//! `geometry_msgs/TwistStamped` it is sent, sends a goal and listens to
//! `/diagnostics`, each by its absolute name (`/odom` is the DDS topic
//! `rt/odom`), so that the daemon's relative names must map the same way.
//! The independent peer, Eclipse Cyclone DDS, is
//! `scripts/ros2.sh`'s and `scripts/ros2_checks.sh`'s.

mod flood;
mod goals;
mod rate;
mod robot;

use crate::alloc_counter;
use crate::common::*;
use crate::daemon::RT_LOCK;
use rhcd::rt::{RunOptions, run};
use robot::{Robot, RobotSpec};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

static WARM: [AtomicU64; 2] = [AtomicU64::new(u64::MAX), AtomicU64::new(0)];
static END: [AtomicU64; 2] = [AtomicU64::new(u64::MAX), AtomicU64::new(u64::MAX)];

/// Counts the fast thread's allocations from tick 1500 (plans warm) on.
fn watch_allocations(tick: u64) {
    let (a, f) = alloc_counter::this_thread();
    if tick == 1_500 {
        WARM[0].store(a, Ordering::Relaxed);
        WARM[1].store(f, Ordering::Relaxed);
    }
    if tick >= 1_500 {
        END[0].store(a, Ordering::Relaxed);
        END[1].store(f, Ordering::Relaxed);
    }
}

/// The regulated point, la = 0.25 m ahead of the axle.
fn point(x: &[f64; 3]) -> (f64, f64) {
    (x[0] + 0.25 * x[2].cos(), x[1] + 0.25 * x[2].sin())
}

#[test]
fn a_kinematic_unicycle_over_ros2_reaches_its_goal_and_hears_diagnostics() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    // config/ros2_kinematic.toml, on a domain of this test's own (so that
    // no other test hears it), with a summary a second.
    let mut cfg = load("config/ros2_kinematic.toml");
    cfg.ros2.as_mut().unwrap().domain_id = 41;
    cfg.summary_interval = 1.0;
    let robot = Robot::start(RobotSpec {
        domain: 41,
        x0: [-0.5, 0.2, 0.3],
        seconds: 6.5,
        // Sent while the robot heads for the first waypoint, (1, 1).
        goals: vec![(2.0, [0.0, -0.5])],
        publish_every: 1,
    });
    let opts = RunOptions {
        duration: Some(6.0),
        hook: Some(watch_allocations),
        ..RunOptions::default()
    };
    let summary = run(&cfg, &opts, Arc::new(AtomicBool::new(false))).expect("the run");
    let seen = robot.join();
    let (px, py) = point(seen.path.last().unwrap());
    let miss = px.hypot(py + 0.5);
    assert!(
        miss < 0.05,
        "the point ended {miss:.3} m from the goal (0, -0.5)"
    );
    assert_eq!((summary.r_x, summary.r_y), (0.0, -0.5), "the set point");
    // Before the goal it was on its way to (1, 1): 1.5 s in, closer to it
    // than at the start.
    let (ax, ay) = point(&seen.path[1_500]);
    let (sx, sy) = point(&seen.path[0]);
    assert!((ax - 1.0).hypot(ay - 1.0) < (sx - 1.0).hypot(sy - 1.0) - 0.3);
    // A status a second with the summary's keys: never ERROR (no trip),
    // OK at least once (WARN is for more than 1 % of ticks without a new
    // state: this robot is a normal thread on a shared machine).
    assert!(
        seen.diagnostics.len() >= 4,
        "{} statuses",
        seen.diagnostics.len()
    );
    assert!(
        seen.diagnostics.iter().any(|d| d.0 == 0),
        "{:?}",
        seen.diagnostics
    );
    for (level, message, keys) in &seen.diagnostics {
        assert!(*level <= 1, "not ERROR: {message}");
        for k in [
            "deadline_misses",
            "ros2_messages_in",
            "ros2_rejected",
            "safety_trips",
        ] {
            assert!(keys.iter().any(|key| key == k), "no {k} in {keys:?}");
        }
    }
    assert_eq!(summary.safety_trips, 0, "{summary:?}");
    assert_eq!(summary.ros2_rejected, 0, "{summary:?}");
    // Every state of the 6 s of control was taken (1 kHz; the robot runs
    // half a second longer).
    assert!(summary.ros2_messages_in >= 5_900, "{summary:?}");
    assert!(summary.ros2_round_trip_p50_us > 0.0, "{summary:?}");
    let (a0, f0) = (
        WARM[0].load(Ordering::Relaxed),
        WARM[1].load(Ordering::Relaxed),
    );
    let (a1, f1) = (
        END[0].load(Ordering::Relaxed),
        END[1].load(Ordering::Relaxed),
    );
    assert_ne!(a0, u64::MAX, "the fast loop reached tick 1500");
    assert_eq!(
        (a1 - a0, f1 - f0),
        (0, 0),
        "allocations and frees on the fast thread"
    );
}
