//! The daemon as a ROS 2 participant (`docs/ros2.md`), against a robot on
//! its own DDS participant in this process: a kinematic unicycle that
//! publishes `nav_msgs/Odometry` at 1 kHz and drives by the
//! `geometry_msgs/TwistStamped` it is sent. The independent peer, Eclipse
//! Cyclone DDS, is `scripts/ros2.sh`'s and `scripts/ros2_checks.sh`'s.

mod robot;

use crate::common::*;
use crate::daemon::RT_LOCK;
use rhcd::config::ros2::{CommandMessage, Ros2Spec, StateMessage, TopicQos};
use rhcd::rt::{RunOptions, run};
use robot::{Robot, RobotSpec};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// A spec on `domain` (each test its own, so that they cannot hear each
/// other) for the kinematic unicycle.
pub fn spec(domain: u16) -> Ros2Spec {
    Ros2Spec {
        domain_id: domain,
        namespace: String::new(),
        node_name: "rhcd".into(),
        state_topic: "odom".into(),
        state: StateMessage::Odometry,
        state_qos: TopicQos::SENSOR_DATA,
        command_topic: "cmd_vel".into(),
        command: CommandMessage::TwistStamped,
        command_qos: TopicQos::COMMAND,
        goal_topic: Some("goal_pose".into()),
        diagnostics_topic: Some("/diagnostics".into()),
        frame_id: "odom".into(),
        child_frame_id: "base_link".into(),
    }
}

#[test]
fn a_kinematic_unicycle_over_ros2_reaches_its_waypoint() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let mut cfg = load("config/kinematic_unicycle.toml");
    cfg.plant.external = true;
    cfg.ros2 = Some(spec(41));
    let x0 = [-0.5, 0.2, 0.3];
    let robot = Robot::start(RobotSpec {
        domain: 41,
        x0,
        seconds: 4.5,
    });
    let stop = Arc::new(AtomicBool::new(false));
    let opts = RunOptions {
        duration: Some(4.0),
        ..RunOptions::default()
    };
    let summary = run(&cfg, &opts, stop).expect("the run");
    let path = robot.join();
    let last = path.last().unwrap();
    // The regulated point, la = 0.25 m ahead of the axle, and the first
    // waypoint (1, 1).
    let (px, py) = (
        last[0] + 0.25 * last[2].cos(),
        last[1] + 0.25 * last[2].sin(),
    );
    let miss = ((px - 1.0).powi(2) + (py - 1.0).powi(2)).sqrt();
    assert!(
        miss < 0.05,
        "the point ended {miss:.3} m from (1, 1): {last:?}"
    );
    assert_eq!(summary.safety_trips, 0, "{summary:?}");
    assert_eq!(summary.ros2_rejected, 0, "{summary:?}");
    // Every state of the 4 s of control was taken (1 kHz; the robot runs
    // half a second longer).
    assert!(summary.ros2_messages_in >= 3_900, "{summary:?}");
    assert!(summary.ros2_round_trip_p50_us > 0.0, "{summary:?}");
}
