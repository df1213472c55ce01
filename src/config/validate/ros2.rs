//! `[ros2]` and `plant.kind = "ros2"`: the table is read only for a ROS 2
//! robot (and `[link]` then refused, since nothing reads it), its names are
//! checked ([`super::ros2_names`]), and which message carries the model is
//! settled here, once: a message that cannot carry the model's states or
//! inputs is refused naming its key, and one left out is chosen from them
//! (docs/ros2.md).

use super::super::keys::ros2 as k;
use super::super::raw::{CommandType, RawConfig, RawRos2, Reliability, StateType};
use super::super::ros2::{CommandMessage, Ros2Spec, StateMessage, TopicQos};
use super::super::{ConfigError, ModelKind};
use super::check::{echo, invalid};
use super::ros2_names::{joints, label, namespace, node_name, optional_topic, topic};
use crate::model::{DoubleIntegrator, ModelSpec, Unicycle, Var};

/// Odometry's states: a pose, and the speeds along and about it.
const ODOMETRY: [&[&str]; 2] = [&["x", "y", "theta"], &["x", "y", "theta", "v", "omega"]];
/// Twist's inputs.
const VELOCITIES: &[&str] = &["v", "omega"];
/// Wrench's inputs.
const WRENCH: &[&str] = &["F", "tau"];

/// What the messages must carry: the model's name, states and inputs.
struct Carried {
    model: &'static str,
    states: Vec<&'static str>,
    inputs: Vec<&'static str>,
}

impl Carried {
    fn of(model: &ModelKind) -> Self {
        let names = |v: &[Var]| v.iter().map(|v| v.name).collect::<Vec<_>>();
        match model {
            ModelKind::DoubleIntegrator => Self {
                model: "double_integrator",
                states: names(&<DoubleIntegrator as ModelSpec<4, 2, 4>>::STATES),
                inputs: names(&<DoubleIntegrator as ModelSpec<4, 2, 4>>::INPUTS),
            },
            ModelKind::Unicycle => Self {
                model: "unicycle",
                states: names(&<Unicycle as ModelSpec<5, 2, 4>>::STATES),
                inputs: names(&<Unicycle as ModelSpec<5, 2, 4>>::INPUTS),
            },
            ModelKind::Named(spec) => Self {
                model: spec.info.kind(),
                states: names(&spec.info.states()),
                inputs: names(&spec.info.inputs()),
            },
        }
    }
}

/// "(x, y, theta)".
fn tuple(names: &[&str]) -> String {
    format!("({})", names.join(", "))
}

/// A name as the file writes it, quoted.
fn written(v: &impl serde::Serialize) -> String {
    toml::Value::try_from(v).map_or_else(|_| String::new(), |v| v.to_string())
}

/// `[ros2]` validated against the model: None unless `plant.kind = "ros2"`.
pub(super) fn ros2(raw: &RawConfig, model: &ModelKind) -> Result<Option<Ros2Spec>, ConfigError> {
    if !super::system::over_ros2(&raw.plant) {
        return match raw.ros2 {
            Some(_) => Err(invalid(
                "ros2",
                "(a table)",
                format!(
                    "is read only with plant.kind = \"ros2\", not {}",
                    super::written_kind(&raw.plant)
                ),
            )),
            None => Ok(None),
        };
    }
    if raw.link.is_some() {
        return Err(invalid(
            "link",
            "(a table)",
            "is not used with plant.kind = \"ros2\" (the robot is reached over [ros2]): remove it",
        ));
    }
    let default = RawRos2::default();
    let env = std::env::var_os(ROS_DOMAIN_ID);
    spec(
        raw.ros2.as_ref().unwrap_or(&default),
        &Carried::of(model),
        env.as_deref(),
    )
    .map(Some)
}

/// The environment variable every ROS 2 node takes its domain from.
pub(in crate::config) const ROS_DOMAIN_ID: &str = "ROS_DOMAIN_ID";

/// The domain: `ros2.domain_id` as written, else `env` (the value of
/// `ROS_DOMAIN_ID`, passed in so that tests need not set the process's
/// environment), else 0. As rcl does, an unset or empty variable means
/// the default; anything else must be a whole number in the key's range,
/// or rhcd would join a domain the robot's nodes are not on.
pub(in crate::config) fn domain_id(
    written: Option<i32>,
    env: Option<&std::ffi::OsStr>,
) -> Result<u16, ConfigError> {
    if let Some(d) = written {
        return Ok(k::DOMAIN_ID.check(d)? as u16);
    }
    let Some(text) = env.map(|v| v.to_string_lossy()) else {
        return Ok(0);
    };
    if text.is_empty() {
        return Ok(0);
    }
    match text.parse::<u16>() {
        Ok(d) if i32::from(d) <= crate::config::limits::MAX_ROS2_DOMAIN_ID => Ok(d),
        _ => Err(invalid(
            ROS_DOMAIN_ID,
            echo(format!("{text:?}")),
            format!(
                "must be a whole number between 0 and {} (taken from the environment because ros2.domain_id is not given; set it right, unset it, or give ros2.domain_id)",
                crate::config::limits::MAX_ROS2_DOMAIN_ID
            ),
        )),
    }
}

/// A reliability and a keep-last depth checked under `depth_key`.
fn qos(
    reliability: Reliability,
    depth_key: &crate::config::keys::Key<u32>,
    depth: u32,
) -> Result<TopicQos, ConfigError> {
    Ok(TopicQos {
        reliable: reliability == Reliability::Reliable,
        depth: depth_key.check(depth)?,
    })
}

fn spec(
    r: &RawRos2,
    carried: &Carried,
    env_domain: Option<&std::ffi::OsStr>,
) -> Result<Ros2Spec, ConfigError> {
    let ns = namespace(&r.namespace)?;
    Ok(Ros2Spec {
        domain_id: domain_id(r.domain_id, env_domain)?,
        node_name: node_name(&r.node_name)?,
        state_topic: topic(k::STATE_TOPIC.name, &r.state_topic, &ns)?,
        state: state(r, carried)?,
        state_qos: qos(r.state_reliability, &k::STATE_DEPTH, r.state_depth)?,
        command_topic: topic(k::COMMAND_TOPIC.name, &r.command_topic, &ns)?,
        command: command(r.command_type, carried)?,
        command_qos: qos(r.command_reliability, &k::COMMAND_DEPTH, r.command_depth)?,
        goal_topic: optional_topic(k::GOAL_TOPIC.name, &r.goal_topic, &ns)?,
        diagnostics_topic: optional_topic(k::DIAGNOSTICS_TOPIC.name, &r.diagnostics_topic, &ns)?,
        frame_id: label(k::FRAME_ID.name, &r.frame_id, "a frame id")?,
        child_frame_id: label(k::CHILD_FRAME_ID.name, &r.child_frame_id, "a frame id")?,
        namespace: ns,
    })
}

/// The state's message: as written if it carries the model's states, else
/// refused; left out, Odometry where it fits and JointState otherwise.
fn state(r: &RawRos2, c: &Carried) -> Result<StateMessage, ConfigError> {
    let odometry = ODOMETRY.contains(&c.states.as_slice());
    let ty = r.state_type.unwrap_or(if odometry {
        StateType::Odometry
    } else {
        StateType::JointState
    });
    let joints_key = k::STATE_JOINTS.name;
    match (ty, &r.state_joints) {
        (StateType::Odometry, _) if !odometry => Err(invalid(
            k::STATE_TYPE.name,
            written(&ty),
            format!(
                "carries states {} or {}; model {} has states {}",
                tuple(ODOMETRY[0]),
                tuple(ODOMETRY[1]),
                c.model,
                tuple(&c.states)
            ),
        )),
        (StateType::Odometry, Some(j)) => Err(invalid(
            joints_key,
            echo(format!("{j:?}")),
            "is read only with ros2.state_type = \"sensor_msgs/JointState\"",
        )),
        (StateType::Odometry, None) => Ok(StateMessage::Odometry),
        (StateType::JointState, None) => Err(invalid(
            joints_key,
            "(none)",
            format!(
                "required with {}{}: names whose positions then velocities are model {}'s states {}",
                written(&ty).trim_matches('"'),
                match r.state_type {
                    None => " (chosen: the model's states are not Odometry's)",
                    Some(_) => "",
                },
                c.model,
                tuple(&c.states)
            ),
        )),
        (StateType::JointState, Some(j)) => {
            if 2 * j.len() != c.states.len() {
                return Err(invalid(
                    joints_key,
                    echo(format!("{j:?}")),
                    format!(
                        "{} joints carry {} states (positions, then velocities); model {} has {} states {}",
                        j.len(),
                        2 * j.len(),
                        c.model,
                        c.states.len(),
                        tuple(&c.states)
                    ),
                ));
            }
            Ok(StateMessage::JointState { joints: joints(j)? })
        }
    }
}

/// The command's message: as written if it carries the model's inputs,
/// else refused; left out, TwistStamped for (v, omega), Wrench for
/// (F, tau), Float64MultiArray otherwise.
fn command(written_type: Option<CommandType>, c: &Carried) -> Result<CommandMessage, ConfigError> {
    let inputs = c.inputs.as_slice();
    let ty = written_type.unwrap_or(if inputs == VELOCITIES {
        CommandType::TwistStamped
    } else if inputs == WRENCH {
        CommandType::Wrench
    } else {
        CommandType::Float64MultiArray
    });
    let (message, needs) = match ty {
        CommandType::Twist => (CommandMessage::Twist, Some(VELOCITIES)),
        CommandType::TwistStamped => (CommandMessage::TwistStamped, Some(VELOCITIES)),
        CommandType::Wrench => (CommandMessage::Wrench, Some(WRENCH)),
        CommandType::Float64MultiArray => (CommandMessage::Float64MultiArray, None),
    };
    match needs {
        Some(needs) if needs != inputs => Err(invalid(
            k::COMMAND_TYPE.name,
            written(&ty),
            format!(
                "carries inputs {}; model {} has inputs {}",
                tuple(needs),
                c.model,
                tuple(inputs)
            ),
        )),
        _ => Ok(message),
    }
}
