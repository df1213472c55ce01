//! `[ros2]` as written (see [`super::raw`]), and the names its message types
//! and reliabilities are written by. The keys' declarations
//! ([`super::keys::ros2`]) ask these enums for their names, and the raw
//! struct takes its defaults from the declarations.

use super::keys::ros2 as k;
use serde::de::DeserializeOwned;
use serde::de::value::{Error, StrDeserializer};
use serde::{Deserialize, Serialize};

/// `ros2.state_type`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
pub enum StateType {
    /// `nav_msgs/Odometry`.
    #[serde(rename = "nav_msgs/Odometry")]
    Odometry,
    /// `sensor_msgs/JointState`.
    #[serde(rename = "sensor_msgs/JointState")]
    JointState,
}

/// `ros2.command_type`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
pub enum CommandType {
    /// `geometry_msgs/Twist`.
    #[serde(rename = "geometry_msgs/Twist")]
    Twist,
    /// `geometry_msgs/TwistStamped`.
    #[serde(rename = "geometry_msgs/TwistStamped")]
    TwistStamped,
    /// `std_msgs/Float64MultiArray`.
    #[serde(rename = "std_msgs/Float64MultiArray")]
    Float64MultiArray,
    /// `geometry_msgs/Wrench`.
    #[serde(rename = "geometry_msgs/Wrench")]
    Wrench,
}

/// `ros2.state_reliability`, `ros2.command_reliability`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Reliability {
    /// Best effort: a lost message is not sent again.
    BestEffort,
    /// Reliable: a lost message is sent again.
    Reliable,
}

/// `[ros2]`: the topics and messages of a robot that is a ROS 2
/// participant (`plant.kind = "ros2"`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)] // the fields are the keys of docs/configuration.md's table
pub struct RawRos2 {
    /// Signed, so that a negative one is refused by its range, naming it;
    /// left out, `ROS_DOMAIN_ID` decides at validation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub domain_id: Option<i32>,
    pub namespace: String,
    pub node_name: String,
    pub state_topic: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub state_rate: Option<f64>,
    pub state_type: Option<StateType>,
    pub state_joints: Option<Vec<String>>,
    pub state_reliability: Reliability,
    pub state_depth: u32,
    pub command_topic: String,
    pub command_type: Option<CommandType>,
    pub command_reliability: Reliability,
    pub command_depth: u32,
    pub goal_topic: String,
    pub diagnostics_topic: String,
    pub frame_id: String,
    pub child_frame_id: String,
}

/// The variant of `T` a declared default names.
///
/// # Panics
/// When the declaration names none of `T`'s (the key-set tests catch it).
fn named<T: DeserializeOwned>(name: &'static str) -> T {
    T::deserialize(StrDeserializer::<Error>::new(name))
        .unwrap_or_else(|e| panic!("a declared default is a name: {e}"))
}

impl Default for RawRos2 {
    fn default() -> Self {
        Self {
            domain_id: None,
            namespace: k::NAMESPACE.value().into(),
            node_name: k::NODE_NAME.value().into(),
            state_topic: k::STATE_TOPIC.value().into(),
            state_rate: None,
            state_type: None,
            state_joints: None,
            state_reliability: named(k::STATE_RELIABILITY.value()),
            state_depth: k::STATE_DEPTH.value(),
            command_topic: k::COMMAND_TOPIC.value().into(),
            command_type: None,
            command_reliability: named(k::COMMAND_RELIABILITY.value()),
            command_depth: k::COMMAND_DEPTH.value(),
            goal_topic: k::GOAL_TOPIC.value().into(),
            diagnostics_topic: k::DIAGNOSTICS_TOPIC.value().into(),
            frame_id: k::FRAME_ID.value().into(),
            child_frame_id: k::CHILD_FRAME_ID.value().into(),
        }
    }
}
