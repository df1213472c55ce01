//! rhcd's ROS 2 node: one DDS participant on `ros2.domain_id` with the
//! state subscription, the command publisher and, when configured, the goal
//! subscription (with `/tf` and `/tf_static`, [`Frames`]) and the
//! diagnostics publisher, each with its message type and QoS. Every call
//! here is made from the ROS 2 link thread; RustDDS runs its own
//! event-loop thread beside it.

use super::command::Command;
use super::frames::Frames;
use super::goal::{goal, goal_in};
use super::msg::{
    DiagnosticArray, Float64MultiArray, JointState, Odometry, PoseStamped, Twist, TwistStamped,
    Typed, Wrench,
};
use super::state::{Rejected, StateReader};
use super::tf::{Pose2, TfRefused};
use crate::config::ros2::{CommandMessage, Ros2Spec, StateMessage, TopicQos};
use nalgebra::SVector;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{
    Context, MessageTypeName, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription,
};
use rustdds::mio1::{Events, Interest, Poll, Token};
use std::time::Duration;

/// Why the node could not be made.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// The participant, a topic, a reader or a writer.
    #[error("ROS 2 (domain {domain}): cannot create {what}: {why}")]
    Create {
        /// The domain.
        domain: u16,
        /// What was being made.
        what: String,
        /// What RustDDS said.
        why: String,
    },
}

/// A state, or why it was refused, with its publisher's writer GUID.
pub enum Taken<const NX: usize> {
    /// A state and its stamp, ns.
    State(SVector<f64, NX>, u64, [u8; 16]),
    /// A message refused (`None`: it could not be decoded).
    Refused(Option<Rejected>),
}

enum StateSub {
    Odometry(Subscription<Odometry>),
    JointState(Subscription<JointState>),
}

enum CommandPub {
    Twist(Publisher<Twist>),
    TwistStamped(Publisher<TwistStamped>),
    Float64MultiArray(Publisher<Float64MultiArray>),
    Wrench(Publisher<Wrench>),
}

/// The node and its endpoints. Fields drop in order: the endpoints before
/// the node, whose participant they are removed from.
pub struct Ros2Node<const NX: usize> {
    state: StateSub,
    command: CommandPub,
    goals: Option<Subscription<PoseStamped>>,
    /// `/tf` and `/tf_static`, heard when goals are taken.
    frames: Option<Frames>,
    diagnostics: Option<Publisher<DiagnosticArray>>,
    node: Node,
    reader: StateReader<NX>,
    frame_id: String,
    child_frame_id: String,
    poll: Poll,
    events: Events,
}

fn qos(q: TopicQos) -> QosProfile {
    let reliability = if q.reliable {
        // A full send window is a command lost, never a wait on this thread.
        Reliability::Reliable {
            when_full: WhenFull::Fail,
        }
    } else {
        Reliability::BestEffort
    };
    QosProfile::publisher_default()
        .reliability(reliability)
        .durability(Durability::Volatile)
        .history(History::KeepLast {
            depth: q.depth as usize,
        })
}

/// The DDS topic of the ROS 2 topic `name` in `namespace` ("" or
/// "/a/b"): `rt` and the name made absolute, as every ROS 2 DDS layer names
/// them (`odom` in "" is `rt/odom`, in "/r1" `rt/r1/odom`; `/odom` is
/// `rt/odom` anywhere).
pub fn dds_topic(namespace: &str, name: &str) -> String {
    if name.starts_with('/') {
        format!("rt{name}")
    } else {
        format!("rt{namespace}/{name}")
    }
}

const STATE: Token = Token(0);
const GOAL: Token = Token(1);

impl<const NX: usize> Ros2Node<NX> {
    /// Joins the domain and creates the endpoints of `spec`.
    pub fn open(spec: &Ros2Spec) -> Result<Self, NodeError> {
        let domain = spec.domain_id;
        let fail = |what: &str| {
            let what = what.to_string();
            move |e: &dyn std::fmt::Debug| NodeError::Create {
                domain,
                what: what.clone(),
                why: format!("{e:?}"),
            }
        };
        let participant = rustdds::DomainParticipantBuilder::new(domain)
            .build()
            .map_err(|e| fail("the participant")(&e))?;
        let context =
            Context::from_domain_participant(participant).map_err(|e| fail("the context")(&e))?;
        let namespace = if spec.namespace.is_empty() {
            "/"
        } else {
            &spec.namespace
        };
        let name = NodeName::new(namespace, &spec.node_name).map_err(|e| fail("the node")(&e))?;
        let mut node = context
            .new_node(name, NodeOptions::new())
            .map_err(|e| fail("the node")(&e))?;
        let topic = |name: &str, package: &str, ty: &str, q: TopicQos| {
            context
                .create_topic(
                    dds_topic(&spec.namespace, name),
                    MessageTypeName::new(package, ty),
                    &qos(q),
                )
                .map_err(|e| fail(name)(&e))
        };
        fn typed<M: Typed>() -> (&'static str, &'static str) {
            (M::PACKAGE, M::NAME)
        }
        let (sp, sn) = match spec.state {
            StateMessage::Odometry => typed::<Odometry>(),
            StateMessage::JointState { .. } => typed::<JointState>(),
        };
        let state_topic = topic(&spec.state_topic, sp, sn, spec.state_qos)?;
        let (cp, cn) = match spec.command {
            CommandMessage::Twist => typed::<Twist>(),
            CommandMessage::TwistStamped => typed::<TwistStamped>(),
            CommandMessage::Float64MultiArray => typed::<Float64MultiArray>(),
            CommandMessage::Wrench => typed::<Wrench>(),
        };
        let command_topic = topic(&spec.command_topic, cp, cn, spec.command_qos)?;
        let goal_topic = spec
            .goal_topic
            .as_deref()
            .map(|t| topic(t, "geometry_msgs", "PoseStamped", TopicQos::COMMAND))
            .transpose()?;
        let diagnostics_topic = spec
            .diagnostics_topic
            .as_deref()
            .map(|t| topic(t, "diagnostic_msgs", "DiagnosticArray", TopicQos::COMMAND))
            .transpose()?;
        let sub_err = |e: &dyn std::fmt::Debug| fail(&spec.state_topic)(e);
        let state = match spec.state {
            StateMessage::Odometry => StateSub::Odometry(
                node.create_subscription(&state_topic, None)
                    .map_err(|e| sub_err(&e))?,
            ),
            StateMessage::JointState { .. } => StateSub::JointState(
                node.create_subscription(&state_topic, None)
                    .map_err(|e| sub_err(&e))?,
            ),
        };
        let pub_err = |e: &dyn std::fmt::Debug| fail(&spec.command_topic)(e);
        let command = match spec.command {
            CommandMessage::Twist => CommandPub::Twist(
                node.create_publisher(&command_topic, None)
                    .map_err(|e| pub_err(&e))?,
            ),
            CommandMessage::TwistStamped => CommandPub::TwistStamped(
                node.create_publisher(&command_topic, None)
                    .map_err(|e| pub_err(&e))?,
            ),
            CommandMessage::Float64MultiArray => CommandPub::Float64MultiArray(
                node.create_publisher(&command_topic, None)
                    .map_err(|e| pub_err(&e))?,
            ),
            CommandMessage::Wrench => CommandPub::Wrench(
                node.create_publisher(&command_topic, None)
                    .map_err(|e| pub_err(&e))?,
            ),
        };
        let mut goals = goal_topic
            .map(|t| node.create_subscription(&t, None))
            .transpose()
            .map_err(|e| fail("the goal subscription")(&e))?;
        let frames = goals
            .as_ref()
            .map(|_| Frames::open(&context, &mut node))
            .transpose()
            .map_err(|(what, why)| NodeError::Create {
                domain,
                what: what.into(),
                why,
            })?;
        let diagnostics = diagnostics_topic
            .map(|t| node.create_publisher(&t, None))
            .transpose()
            .map_err(|e| fail("the diagnostics publisher")(&e))?;
        let poll = Poll::new().map_err(|e| fail("a poll")(&e))?;
        let mut state = state;
        let registry = poll.registry();
        match &mut state {
            StateSub::Odometry(s) => registry.register(s, STATE, Interest::READABLE),
            StateSub::JointState(s) => registry.register(s, STATE, Interest::READABLE),
        }
        .map_err(|e| fail("a poll")(&e))?;
        if let Some(g) = goals.as_mut() {
            registry
                .register(g, GOAL, Interest::READABLE)
                .map_err(|e| fail("a poll")(&e))?;
        }
        Ok(Self {
            node,
            state,
            reader: StateReader::new(spec),
            command,
            goals,
            frames,
            diagnostics,
            frame_id: spec.frame_id.clone(),
            child_frame_id: spec.child_frame_id.clone(),
            poll,
            events: Events::with_capacity(8),
        })
    }

    /// Waits at most `timeout_ns` for a state or a goal to arrive: on the
    /// poll's own descriptor with ppoll, since mio's timeout counts in whole
    /// milliseconds (the send that follows would be up to a tick late), then
    /// takes its events. Readiness is edge-triggered: the takes that follow
    /// drain it.
    pub fn wait(&mut self, timeout_ns: u64) {
        crate::os::wait_readable(&self.poll, timeout_ns);
        let _ = self.poll.poll(&mut self.events, Some(Duration::ZERO));
    }

    /// Takes one waiting state message, if any.
    pub fn take_state(&mut self) -> Option<Taken<NX>> {
        fn taken<const NX: usize, M>(
            r: ros2_client::ReadResult<Option<(M, ros2_client::MessageInfo)>>,
            read: impl Fn(&M) -> Result<(SVector<f64, NX>, u64), Rejected>,
        ) -> Option<Taken<NX>> {
            match r {
                Ok(None) => None,
                Err(_) => Some(Taken::Refused(None)),
                Ok(Some((m, info))) => Some(match read(&m) {
                    Ok((x, stamp)) => Taken::State(x, stamp, info.publisher_gid().to_bytes16()),
                    Err(why) => Taken::Refused(Some(why)),
                }),
            }
        }
        let reader = &self.reader;
        match &self.state {
            StateSub::Odometry(s) => taken(s.take(), |m| reader.odometry(m)),
            StateSub::JointState(s) => taken(s.take(), |m| reader.joint_state(m)),
        }
    }

    /// Takes the transforms arrived on `/tf` and `/tf_static`, if goals
    /// are taken; `refused` hears each one not kept.
    pub fn take_frames(&mut self, refused: impl FnMut(Option<&TfRefused>)) {
        if let Some(f) = self.frames.as_mut() {
            f.take(refused);
        }
    }

    /// Takes one waiting goal, if any: its pose in the odometry's frame
    /// (`ros2.frame_id`), or why not.
    pub fn take_goal(&mut self) -> Option<Result<Pose2, Option<Rejected>>> {
        let frames = &self.frames.as_ref()?.buffer;
        match self.goals.as_ref()?.take() {
            Ok(None) => None,
            Err(_) => Some(Err(None)),
            Ok(Some((m, _))) => Some(
                goal(&m)
                    .and_then(|g| goal_in(g, &m.header.frame_id, &self.frame_id, frames))
                    .map_err(Some),
            ),
        }
    }

    /// Publishes the command `u` (answering the state stamped
    /// `answers_stamp_ns`); false when it could not be sent.
    pub fn publish(&self, u: &[f64], answers_stamp_ns: u64) -> bool {
        let c = Command { u };
        match &self.command {
            CommandPub::Twist(p) => p.publish(c.twist()).is_ok(),
            CommandPub::TwistStamped(p) => p
                .publish(c.twist_stamped(answers_stamp_ns, &self.child_frame_id))
                .is_ok(),
            CommandPub::Float64MultiArray(p) => p.publish(c.array()).is_ok(),
            CommandPub::Wrench(p) => p.publish(c.wrench()).is_ok(),
        }
    }

    /// Publishes `d` on the diagnostics topic, if there is one.
    pub fn publish_diagnostics(&self, d: DiagnosticArray) {
        if let Some(p) = &self.diagnostics {
            let _ = p.publish(d);
        }
    }

    /// The node's fully qualified name, for the diagnostics' hardware id.
    pub fn name(&self) -> String {
        self.node.fully_qualified_name()
    }
}

#[cfg(test)]
mod tests {
    use super::dds_topic;

    #[test]
    fn a_ros2_topic_is_its_absolute_name_under_rt() {
        // ROS 2's name mapping (design article "Topic and Service name
        // mapping to DDS"): "rt" + the fully qualified name.
        assert_eq!(dds_topic("", "odom"), "rt/odom");
        assert_eq!(dds_topic("", "/odom"), "rt/odom");
        assert_eq!(dds_topic("/r1", "odom"), "rt/r1/odom");
        assert_eq!(dds_topic("/r1", "/diagnostics"), "rt/diagnostics");
        assert_eq!(
            dds_topic("/a/b", "effort_controller/commands"),
            "rt/a/b/effort_controller/commands"
        );
    }
}
