//! The daemon's command as the ROS 2 message the robot takes: the model's
//! inputs placed in the fields `docs/ros2.md` names, every other field 0.

use super::msg::{Float64MultiArray, Header, Time, Twist, TwistStamped, Vector3, Wrench};

/// One command: the model's inputs in order.
pub struct Command<'a> {
    /// The inputs.
    pub u: &'a [f64],
}

impl Command<'_> {
    fn planar(&self) -> (Vector3, Vector3) {
        let along = Vector3 {
            x: self.u[0],
            ..Vector3::default()
        };
        let about = Vector3 {
            z: self.u[1],
            ..Vector3::default()
        };
        (along, about)
    }

    /// (v, ω) as `linear.x`, `angular.z`.
    pub fn twist(&self) -> Twist {
        let (linear, angular) = self.planar();
        Twist { linear, angular }
    }

    /// The twist, stamped with the answered state's stamp, in `frame_id`.
    pub fn twist_stamped(&self, stamp_ns: u64, frame_id: &str) -> TwistStamped {
        TwistStamped {
            header: Header {
                stamp: Time::from_ns(stamp_ns),
                frame_id: frame_id.to_string(),
            },
            twist: self.twist(),
        }
    }

    /// The inputs as `data`.
    pub fn array(&self) -> Float64MultiArray {
        Float64MultiArray {
            data: self.u.to_vec(),
            ..Float64MultiArray::default()
        }
    }

    /// (F, τ) as `force.x`, `torque.z`.
    pub fn wrench(&self) -> Wrench {
        let (force, torque) = self.planar();
        Wrench { force, torque }
    }
}
