//! The validated `[ros2]` table: which topics and message types carry the
//! robot's state and the daemon's commands when `plant.kind = "ros2"`, and
//! the goals and diagnostics beside them. Which message fits which model is
//! checked at validation, so the link thread maps without asking.

/// How a topic's messages are delivered (ROS 2's QoS reliability, with a
/// keep-last history of `depth`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TopicQos {
    /// Reliable (true) or best effort (false).
    pub reliable: bool,
    /// Keep-last depth, at least 1.
    pub depth: u32,
}

impl TopicQos {
    /// ROS 2's sensor-data profile: best effort, keep last 1.
    pub const SENSOR_DATA: TopicQos = TopicQos {
        reliable: false,
        depth: 1,
    };
    /// Reliable, keep last 1: the newest command is the one that counts.
    pub const COMMAND: TopicQos = TopicQos {
        reliable: true,
        depth: 1,
    };
}

/// The message the robot's state arrives in.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StateMessage {
    /// `nav_msgs/Odometry`: (x, y, θ) from the pose (θ the quaternion's yaw),
    /// and (v, ω) from the twist's `linear.x` and `angular.z` when the model
    /// has them.
    Odometry,
    /// `sensor_msgs/JointState`: the positions of `joints`, then their
    /// velocities, in that order, found by name.
    JointState {
        /// `ros2.state_joints`.
        joints: Vec<String>,
    },
}

impl StateMessage {
    /// Its ROS 2 type name.
    pub fn type_name(&self) -> &'static str {
        match self {
            StateMessage::Odometry => "nav_msgs/Odometry",
            StateMessage::JointState { .. } => "sensor_msgs/JointState",
        }
    }
}

/// The message the daemon's command leaves in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CommandMessage {
    /// `geometry_msgs/Twist`: `linear.x` = v, `angular.z` = ω.
    Twist,
    /// `geometry_msgs/TwistStamped`: the same, stamped.
    TwistStamped,
    /// `std_msgs/Float64MultiArray`: the model's inputs in order.
    Float64MultiArray,
    /// `geometry_msgs/Wrench`: `force.x` = F, `torque.z` = τ.
    Wrench,
}

/// `[ros2]`, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct Ros2Spec {
    /// `ros2.domain_id` (0..=232).
    pub domain_id: u16,
    /// `ros2.namespace`: "" or an absolute ROS 2 namespace such as "/robot1".
    pub namespace: String,
    /// `ros2.node_name`.
    pub node_name: String,
    /// `ros2.state_topic`, a ROS 2 topic name ("odom", relative to the
    /// namespace, or "/odom").
    pub state_topic: String,
    /// `ros2.state_type`.
    pub state: StateMessage,
    /// `ros2.state_reliability` and `ros2.state_depth`.
    pub state_qos: TopicQos,
    /// `ros2.command_topic`.
    pub command_topic: String,
    /// `ros2.command_type`.
    pub command: CommandMessage,
    /// `ros2.command_reliability` and `ros2.command_depth`.
    pub command_qos: TopicQos,
    /// `ros2.goal_topic`: `geometry_msgs/PoseStamped` goals (None: "").
    pub goal_topic: Option<String>,
    /// `ros2.diagnostics_topic`: `diagnostic_msgs/DiagnosticArray` at each
    /// summary (None: "").
    pub diagnostics_topic: Option<String>,
    /// `ros2.frame_id`: the frame states must be in (Odometry's
    /// `header.frame_id`) and goals are taken into (through `/tf` when a
    /// PoseStamped's is another); "" accepts any, and goals as they are.
    pub frame_id: String,
    /// `ros2.child_frame_id`: Odometry's `child_frame_id` ("" accepts any);
    /// also the frame of a TwistStamped command.
    pub child_frame_id: String,
}
