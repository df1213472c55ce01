//! `[ros2]`: the robot as a ROS 2 participant (`plant.kind = "ros2"`,
//! docs/ros2.md). Every key needs a restart: the DDS participant, its topics
//! and their types are set up once, when the daemon starts.

use super::{Absent::*, Key, Range::*};
use crate::config::kinds::names;
use crate::config::limits::{MAX_ROS2_DEPTH, MAX_ROS2_DOMAIN_ID, STATE_RATE_HZ};
use crate::config::raw::{CommandType, Reliability, StateType};

fn state_types() -> &'static [&'static str] {
    names::<StateType>()
}
fn command_types() -> &'static [&'static str] {
    names::<CommandType>()
}
fn reliabilities() -> &'static [&'static str] {
    names::<Reliability>()
}

/// `ros2.domain_id`.
pub const DOMAIN_ID: Key<i32> = Key {
    name: "ros2.domain_id",
    default: Chosen("`ROS_DOMAIN_ID` (unset: 0)"),
    range: Between(0.0, MAX_ROS2_DOMAIN_ID as f64, ""),
    doc: "the DDS domain: rhcd and the robot must share it. Left out, the environment's `ROS_DOMAIN_ID` is taken, as every ROS 2 node takes it (unset or empty: 0; any other value that is not a whole number from 0 to 232 is refused, naming it)",
};
/// `ros2.namespace`.
pub const NAMESPACE: Key<&str> = Key {
    name: "ros2.namespace",
    default: Is(""),
    range: Any,
    doc: "the node's namespace, relative topics are in it: `\"\"` or an absolute ROS 2 name such as `/robot1`",
};
/// `ros2.node_name`.
pub const NODE_NAME: Key<&str> = Key {
    name: "ros2.node_name",
    default: Is("rhcd"),
    range: Any,
    doc: "the node's name: a letter or `_`, then letters, digits and `_`",
};
/// `ros2.state_topic`.
pub const STATE_TOPIC: Key<&str> = Key {
    name: "ros2.state_topic",
    default: Is("odom"),
    range: Any,
    doc: "the topic the robot's state arrives on (a ROS 2 topic name, relative to the namespace unless it starts with `/`)",
};
/// `ros2.state_rate`.
pub const STATE_RATE: Key<f64> = Key {
    name: "ros2.state_rate",
    default: Unset,
    range: Between(STATE_RATE_HZ.0, STATE_RATE_HZ.1, " Hz"),
    doc: "how many states a second the robot publishes (diff_drive_controller's odometry: 50): a state is stale once older than 3 periods, and `safety.max_sample_age` follows it; left out, one state a tick is assumed and the summary's `state_rate_hz` says what arrived",
};
/// `ros2.state_type`.
pub const STATE_TYPE: Key<&str> = Key {
    name: "ros2.state_type",
    default: Chosen("by the model"),
    range: OneOf(state_types),
    doc: "the state's message (docs/ros2.md says which fits which model); left out: Odometry where it fits, else JointState",
};
/// `ros2.state_joints`.
pub const STATE_JOINTS: Key<&[&str]> = Key {
    name: "ros2.state_joints",
    default: Unset,
    range: Any,
    doc: "a JointState's joints, distinct names: their positions then their velocities are the model's states, so NX = 2 × their number (required for JointState, refused otherwise)",
};
/// `ros2.state_reliability`.
pub const STATE_RELIABILITY: Key<&str> = Key {
    name: "ros2.state_reliability",
    default: Is("best_effort"),
    range: OneOf(reliabilities),
    doc: "the state reader's QoS reliability (a best-effort reader matches a reliable robot too)",
};
/// `ros2.state_depth`.
pub const STATE_DEPTH: Key<u32> = Key {
    name: "ros2.state_depth",
    default: Is(1),
    range: Between(1.0, MAX_ROS2_DEPTH as f64, ""),
    doc: "the state reader's keep-last depth",
};
/// `ros2.command_topic`.
pub const COMMAND_TOPIC: Key<&str> = Key {
    name: "ros2.command_topic",
    default: Is("cmd_vel"),
    range: Any,
    doc: "the topic the daemon's command leaves on",
};
/// `ros2.command_type`.
pub const COMMAND_TYPE: Key<&str> = Key {
    name: "ros2.command_type",
    default: Chosen("by the model"),
    range: OneOf(command_types),
    doc: "the command's message; left out: TwistStamped for inputs (v, omega), Wrench for (F, tau), else Float64MultiArray",
};
/// `ros2.command_reliability`.
pub const COMMAND_RELIABILITY: Key<&str> = Key {
    name: "ros2.command_reliability",
    default: Is("reliable"),
    range: OneOf(reliabilities),
    doc: "the command writer's QoS reliability",
};
/// `ros2.command_depth`.
pub const COMMAND_DEPTH: Key<u32> = Key {
    name: "ros2.command_depth",
    default: Is(1),
    range: Between(1.0, MAX_ROS2_DEPTH as f64, ""),
    doc: "the command writer's keep-last depth",
};
/// `ros2.goal_topic`.
pub const GOAL_TOPIC: Key<&str> = Key {
    name: "ros2.goal_topic",
    default: Is("goal_pose"),
    range: Any,
    doc: "`geometry_msgs/PoseStamped` goals (RViz's \"2D Goal Pose\") that set the set point; `\"\"`: none taken",
};
/// `ros2.diagnostics_topic`.
pub const DIAGNOSTICS_TOPIC: Key<&str> = Key {
    name: "ros2.diagnostics_topic",
    default: Is("/diagnostics"),
    range: Any,
    doc: "`diagnostic_msgs/DiagnosticArray` at each summary; `\"\"`: none published",
};
/// `ros2.frame_id`.
pub const FRAME_ID: Key<&str> = Key {
    name: "ros2.frame_id",
    default: Is("odom"),
    range: Any,
    doc: "the frame states must be in (their `header.frame_id`), and goals are taken into: a goal in another frame is taken through the transforms heard on `/tf` and `/tf_static` (docs/ros2.md); `\"\"` accepts any, goals as they are",
};
/// `ros2.child_frame_id`.
pub const CHILD_FRAME_ID: Key<&str> = Key {
    name: "ros2.child_frame_id",
    default: Is("base_link"),
    range: Any,
    doc: "an Odometry's `child_frame_id` (`\"\"` accepts any), and a TwistStamped command's frame",
};
