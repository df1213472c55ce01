//! A robot's state from its ROS 2 message: which fields are the model's
//! states, and which messages are refused before they reach the session
//! lock (non-finite or absurd numbers, a degenerate quaternion, the wrong
//! frame, missing joints). Refusing here keeps the fast loop's sample
//! finite whatever a publisher sends.

use super::msg::{Header, JointState, Odometry, PoseStamped};
use crate::config::ros2::{Ros2Spec, StateMessage};
use nalgebra::{SVector, Vector2};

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
        }
    }
}

fn sane(v: f64) -> Result<f64, Rejected> {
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

/// The set point a goal names: (x, y) of its position, in `frame_id`.
pub fn goal(m: &PoseStamped, frame_id: &str) -> Result<Vector2<f64>, Rejected> {
    frame("frame_id", &m.header.frame_id, frame_id)?;
    Ok(Vector2::new(
        sane(m.pose.position.x)?,
        sane(m.pose.position.y)?,
    ))
}
