//! A robot's state from its ROS 2 message: which fields are the model's
//! states, and which messages are refused before they reach the session
//! lock (non-finite or absurd numbers, a degenerate quaternion, the wrong
//! frame, missing joints). Refusing here keeps the fast loop's sample
//! finite whatever a publisher sends.

use super::msg::{Header, JointState, Odometry};
use crate::config::ros2::{Ros2Spec, StateMessage};
use nalgebra::SVector;

/// Above this magnitude a number in a state is refused as absurd: nothing
/// a robot measures is that large, and squares of it stay finite.
pub const MAX_MAGNITUDE: f64 = 1e6;
/// A quaternion shorter than this has no direction.
const MIN_QUATERNION_NORM: f64 = 1e-6;

/// Why a message was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Rejected {
    /// A field used is NaN or infinite, or above [`MAX_MAGNITUDE`].
    #[error("a number in it is not finite or above 1e6 in magnitude")]
    Number,
    /// The orientation has (nearly) zero norm.
    #[error("its quaternion has norm below 1e-6")]
    Quaternion,
    /// `header.frame_id` or `child_frame_id` is not the configured one.
    #[error("{which} is \"{got}\", not \"{want}\" (ros2.{which})")]
    Frame {
        /// Which of the two.
        which: &'static str,
        /// What came.
        got: String,
        /// What `ros2.frame_id` / `ros2.child_frame_id` asks for.
        want: String,
    },
    /// A joint of `ros2.state_joints` is not in the message.
    #[error("joint \"{0}\" of ros2.state_joints is missing")]
    MissingJoint(String),
    /// `position` or `velocity` has fewer entries than `name`.
    #[error("its position or velocity array is shorter than its names")]
    ShortArrays,
    /// A stamp before the clock's zero, or `nanosec` ≥ 10⁹.
    #[error("its header.stamp is not a valid time")]
    Stamp,
    /// A goal in a frame no chain of `/tf` and `/tf_static` transforms
    /// heard links to the odometry's.
    #[error(
        "no transform from its frame \"{from}\" to \"{to}\" (ros2.frame_id) has been heard on /tf or /tf_static"
    )]
    NoTransform {
        /// The goal's `header.frame_id` (cut for the log).
        from: String,
        /// `ros2.frame_id`.
        to: String,
    },
}

impl Rejected {
    /// One bit per kind, for logging each kind once.
    pub fn bit(&self) -> u32 {
        1 << match self {
            Rejected::Number => 0,
            Rejected::Quaternion => 1,
            Rejected::Frame { .. } => 2,
            Rejected::MissingJoint(_) => 3,
            Rejected::ShortArrays => 4,
            Rejected::Stamp => 5,
            Rejected::NoTransform { .. } => 6,
        }
    }
}

pub(super) fn sane(v: f64) -> Result<f64, Rejected> {
    if v.is_finite() && v.abs() <= MAX_MAGNITUDE {
        Ok(v)
    } else {
        Err(Rejected::Number)
    }
}

/// The yaw of a quaternion (x, y, z, w), about z, in (−π, π].
pub fn yaw(x: f64, y: f64, z: f64, w: f64) -> Result<f64, Rejected> {
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    if !norm.is_finite() {
        return Err(Rejected::Number);
    }
    if norm < MIN_QUATERNION_NORM {
        return Err(Rejected::Quaternion);
    }
    // Both arguments scale with the norm squared: no need to normalise.
    Ok((2.0 * (w * z + x * y)).atan2(w * w + x * x - y * y - z * z))
}

/// Reads states of one model from one kind of message.
#[derive(Clone, Debug)]
pub struct StateReader<const NX: usize> {
    message: StateMessage,
    frame_id: String,
    child_frame_id: String,
}

fn frame(which: &'static str, got: &str, want: &str) -> Result<(), Rejected> {
    if want.is_empty() || got == want {
        Ok(())
    } else {
        Err(Rejected::Frame {
            which,
            got: got.chars().take(64).collect(),
            want: want.to_string(),
        })
    }
}

fn stamp(h: &Header) -> Result<u64, Rejected> {
    h.stamp.to_ns().ok_or(Rejected::Stamp)
}

impl<const NX: usize> StateReader<NX> {
    /// The reader `spec` asks for (its fit to the model was validated).
    pub fn new(spec: &Ros2Spec) -> Self {
        Self {
            message: spec.state.clone(),
            frame_id: spec.frame_id.clone(),
            child_frame_id: spec.child_frame_id.clone(),
        }
    }

    /// (x, y, θ[, v, ω]) and the stamp, ns, of an Odometry.
    pub fn odometry(&self, m: &Odometry) -> Result<(SVector<f64, NX>, u64), Rejected> {
        frame("frame_id", &m.header.frame_id, &self.frame_id)?;
        frame("child_frame_id", &m.child_frame_id, &self.child_frame_id)?;
        let p = &m.pose.pose;
        let q = &p.orientation;
        let mut x = SVector::<f64, NX>::zeros();
        let t = &m.twist.twist;
        let values = [
            p.position.x,
            p.position.y,
            yaw(q.x, q.y, q.z, q.w)?,
            t.linear.x,
            t.angular.z,
        ];
        for (xi, v) in x.iter_mut().zip(values) {
            *xi = sane(v)?;
        }
        Ok((x, stamp(&m.header)?))
    }

    /// The positions of the configured joints, then their velocities, and
    /// the stamp, ns, of a JointState.
    pub fn joint_state(&self, m: &JointState) -> Result<(SVector<f64, NX>, u64), Rejected> {
        let StateMessage::JointState { joints } = &self.message else {
            unreachable!("a JointState reader");
        };
        if m.position.len() < m.name.len() || m.velocity.len() < m.name.len() {
            return Err(Rejected::ShortArrays);
        }
        let mut x = SVector::<f64, NX>::zeros();
        let k = joints.len();
        for (i, joint) in joints.iter().enumerate() {
            let Some(at) = m.name.iter().position(|n| n == joint) else {
                return Err(Rejected::MissingJoint(joint.clone()));
            };
            x[i] = sane(m.position[at])?;
            x[k + i] = sane(m.velocity[at])?;
        }
        Ok((x, stamp(&m.header)?))
    }
}

#[cfg(test)]
mod tests {
    use super::{Rejected, StateReader, yaw};
    use crate::config::ros2::{CommandMessage, Ros2Spec, StateMessage, TopicQos};
    use crate::ros2::msg::{Header, JointState, Odometry};
    use std::f64::consts::PI;

    fn spec(state: StateMessage) -> Ros2Spec {
        Ros2Spec {
            domain_id: 0,
            namespace: String::new(),
            node_name: "rhcd".into(),
            state_topic: "odom".into(),
            state,
            state_qos: TopicQos::SENSOR_DATA,
            command_topic: "cmd_vel".into(),
            command: CommandMessage::Wrench,
            command_qos: TopicQos::COMMAND,
            goal_topic: None,
            diagnostics_topic: None,
            frame_id: "odom".into(),
            child_frame_id: "base_link".into(),
        }
    }

    /// An odometry at (1, 2) heading `theta` (a rotation about z by the
    /// axis-angle formula, scaled by `scale`), moving (0.5, -0.25).
    fn odometry(theta: f64, scale: f64) -> Odometry {
        let mut m = Odometry {
            header: Header {
                frame_id: "odom".into(),
                ..Header::default()
            },
            child_frame_id: "base_link".into(),
            ..Odometry::default()
        };
        m.header.stamp.sec = 3;
        m.header.stamp.nanosec = 5;
        let p = &mut m.pose.pose;
        (p.position.x, p.position.y) = (1.0, 2.0);
        p.orientation.z = scale * (theta / 2.0).sin();
        p.orientation.w = scale * (theta / 2.0).cos();
        (m.twist.twist.linear.x, m.twist.twist.angular.z) = (0.5, -0.25);
        m
    }

    #[test]
    fn the_yaw_is_the_rotation_about_z_whatever_the_quaternions_scale() {
        for k in -7..=7 {
            let theta = 0.45 * k as f64;
            let want = (theta + PI).rem_euclid(2.0 * PI) - PI;
            for scale in [1.0, 1e-3, 7.0] {
                let (qz, qw) = (scale * (theta / 2.0).sin(), scale * (theta / 2.0).cos());
                let got = yaw(0.0, 0.0, qz, qw).unwrap();
                assert!(
                    (got - want).abs() < 1e-12,
                    "θ {theta}, scale {scale}: {got}"
                );
            }
        }
        // A roll of π/2 about x leaves the heading 0: the robot is on its side.
        let r = (PI / 4.0).sin();
        assert!(yaw(r, 0.0, 0.0, r).unwrap().abs() < 1e-12);
        assert_eq!(yaw(0.0, 0.0, 0.0, 0.0), Err(Rejected::Quaternion));
        assert_eq!(yaw(0.0, 0.0, 1e-7, 0.0), Err(Rejected::Quaternion));
        assert_eq!(yaw(f64::NAN, 0.0, 0.0, 1.0), Err(Rejected::Number));
        assert_eq!(yaw(1e308, 1e308, 0.0, 1.0), Err(Rejected::Number));
    }

    #[test]
    fn an_odometry_gives_pose_and_twist_and_its_stamp() {
        let five = StateReader::<5>::new(&spec(StateMessage::Odometry));
        let (x, stamp) = five.odometry(&odometry(2.0, 1.0)).unwrap();
        assert_eq!(stamp, 3_000_000_005);
        let want = [1.0, 2.0, 2.0, 0.5, -0.25];
        assert!((0..5).all(|i| (x[i] - want[i]).abs() < 1e-12), "{x}");
        let three = StateReader::<3>::new(&spec(StateMessage::Odometry));
        let (x, _) = three.odometry(&odometry(-1.0, 3.0)).unwrap();
        assert!((x[2] + 1.0).abs() < 1e-12, "{x}");
    }

    #[test]
    fn bad_odometry_is_refused_with_its_reason() {
        let r = StateReader::<5>::new(&spec(StateMessage::Odometry));
        let mut m = odometry(0.0, 1.0);
        m.pose.pose.position.x = f64::NAN;
        assert_eq!(r.odometry(&m).unwrap_err(), Rejected::Number);
        let mut m = odometry(0.0, 1.0);
        m.twist.twist.angular.z = 1e308;
        assert_eq!(r.odometry(&m).unwrap_err(), Rejected::Number);
        let mut m = odometry(0.0, 1.0);
        m.twist.twist.linear.x = f64::INFINITY;
        assert_eq!(r.odometry(&m).unwrap_err(), Rejected::Number);
        assert_eq!(
            r.odometry(&odometry(0.0, 0.0)).unwrap_err(),
            Rejected::Quaternion
        );
        let mut m = odometry(0.0, 1.0);
        m.header.frame_id = "map".into();
        assert!(matches!(
            r.odometry(&m),
            Err(Rejected::Frame {
                which: "frame_id",
                ..
            })
        ));
        let mut m = odometry(0.0, 1.0);
        m.child_frame_id = "x".repeat(100_000);
        let Err(Rejected::Frame { got, .. }) = r.odometry(&m) else {
            panic!("the child frame")
        };
        assert_eq!(got.len(), 64, "a long frame is cut for the log");
        let mut m = odometry(0.0, 1.0);
        m.header.stamp.sec = -1;
        assert_eq!(r.odometry(&m).unwrap_err(), Rejected::Stamp);
        // Unused fields may hold anything.
        let mut m = odometry(0.0, 1.0);
        m.pose.pose.position.z = f64::NAN;
        m.twist.twist.linear.y = 1e308;
        assert!(r.odometry(&m).is_ok());
    }

    #[test]
    fn a_joint_state_is_read_by_name_positions_then_velocities() {
        let joints = vec!["cart".to_string(), "pole".to_string()];
        let r = StateReader::<4>::new(&spec(StateMessage::JointState { joints }));
        let m = JointState {
            name: vec!["wheel".into(), "pole".into(), "cart".into()],
            position: vec![9.0, 3.0, 0.5],
            velocity: vec![9.0, -1.0, 0.25],
            ..JointState::default()
        };
        let (x, _) = r.joint_state(&m).unwrap();
        assert_eq!(x.as_slice(), &[0.5, 3.0, 0.25, -1.0]);
        let missing = JointState {
            name: vec!["cart".into()],
            position: vec![0.0],
            velocity: vec![0.0],
            ..JointState::default()
        };
        assert_eq!(
            r.joint_state(&missing).unwrap_err(),
            Rejected::MissingJoint("pole".into())
        );
        let short = JointState {
            velocity: vec![0.0, 0.0],
            ..m.clone()
        };
        assert_eq!(r.joint_state(&short).unwrap_err(), Rejected::ShortArrays);
        let nan = JointState {
            position: vec![9.0, f64::NAN, 0.5],
            ..m
        };
        assert_eq!(r.joint_state(&nan).unwrap_err(), Rejected::Number);
    }
}
