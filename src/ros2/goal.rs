//! A goal from the goal topic (`geometry_msgs/PoseStamped`, RViz's "2D
//! Goal Pose"): its pose in its own frame, then in the odometry's, through
//! the transforms heard on `/tf` and `/tf_static` ([`TfBuffer`]). The set
//! point takes (x, y); the heading is carried through the transform so that
//! a pose goal can use it.

use super::msg::PoseStamped;
use super::state::{Rejected, sane, yaw};
use super::tf::{Pose2, TfBuffer};

/// The pose a goal names in its own frame: (x, y) of its position and the
/// yaw of its orientation (a quaternion of any norm; one of norm below
/// 1e-6 or not finite is refused).
pub fn goal(m: &PoseStamped) -> Result<Pose2, Rejected> {
    let (p, q) = (&m.pose.position, &m.pose.orientation);
    Ok(Pose2 {
        x: sane(p.x)?,
        y: sane(p.y)?,
        yaw: yaw(q.x, q.y, q.z, q.w)?,
    })
}

/// A goal's pose `g` in `header_frame` taken into the odometry's frame
/// `frame_id` through `frames`: as it is when the two are the same (or
/// `frame_id` is "", which takes any), else through the transforms that
/// link them, or refused naming both frames.
pub fn goal_in(
    g: Pose2,
    header_frame: &str,
    frame_id: &str,
    frames: &TfBuffer,
) -> Result<Pose2, Rejected> {
    if frame_id.is_empty() || header_frame == frame_id {
        return Ok(g);
    }
    let Some(there) = frames.lookup(frame_id, header_frame) else {
        return Err(Rejected::NoTransform {
            from: header_frame.chars().take(64).collect(),
            to: frame_id.to_string(),
        });
    };
    let g = there.then(&g);
    Ok(Pose2 {
        x: sane(g.x)?,
        y: sane(g.y)?,
        yaw: g.yaw,
    })
}

#[cfg(test)]
mod tests {
    use super::{goal, goal_in};
    use crate::ros2::msg::{PoseStamped, TransformStamped};
    use crate::ros2::state::Rejected;
    use crate::ros2::tf::{Pose2, TfBuffer};

    #[test]
    fn a_goal_is_its_pose_and_is_taken_as_is_in_the_configured_frame() {
        let mut g = PoseStamped::default();
        g.header.frame_id = "odom".into();
        (g.pose.position.x, g.pose.position.y) = (1.5, -2.0);
        // A heading of 2 rad, at a quaternion norm of 3.
        (g.pose.orientation.z, g.pose.orientation.w) = (3.0 * 1f64.sin(), 3.0 * 1f64.cos());
        let p = goal(&g).unwrap();
        assert_eq!((p.x, p.y), (1.5, -2.0));
        assert!((p.yaw - 2.0).abs() < 1e-12, "{p:?}");
        let none = TfBuffer::new();
        assert_eq!(goal_in(p, "odom", "odom", &none).unwrap(), p);
        assert_eq!(
            goal_in(p, "map", "", &none).unwrap(),
            p,
            "\"\" takes any frame"
        );
        assert_eq!(
            goal_in(p, "map", "odom", &none).unwrap_err().to_string(),
            "no transform from its frame \"map\" to \"odom\" (ros2.frame_id) has been heard on /tf or /tf_static"
        );
        g.pose.position.y = f64::NAN;
        assert_eq!(goal(&g).unwrap_err(), Rejected::Number);
    }

    #[test]
    fn a_goal_in_map_is_taken_into_odom_with_its_heading() {
        let mut frames = TfBuffer::new();
        let mut t = TransformStamped::default();
        t.header.frame_id = "map".into();
        t.child_frame_id = "odom".into();
        (t.transform.translation.x, t.transform.translation.y) = (1.0, 0.5);
        (t.transform.rotation.z, t.transform.rotation.w) = (0.15f64.sin(), 0.15f64.cos());
        frames.insert(&t).unwrap();
        let g = Pose2 {
            x: 1.5,
            y: 0.2,
            yaw: 0.5,
        };
        // R(−0.3)·((1.5, 0.2) − (1, 0.5)), by hand (tf_tests.rs), heading
        // 0.5 − 0.3.
        let p = goal_in(g, "map", "odom", &frames).unwrap();
        assert!((p.x - 0.389_012_182_564_401_1).abs() < 1e-12, "{p:?}");
        assert!((p.y + 0.434_361_050_068_351_6).abs() < 1e-12, "{p:?}");
        assert!((p.yaw - 0.2).abs() < 1e-12, "{p:?}");
        // The odometry's frame is not moved by it.
        assert_eq!(goal_in(g, "odom", "odom", &frames).unwrap(), g);
    }

    #[test]
    fn a_goal_with_no_orientation_is_refused() {
        let mut g = PoseStamped::default();
        assert!(goal(&g).is_ok(), "the default orientation is the identity");
        g.pose.orientation.w = 0.0;
        assert_eq!(goal(&g).unwrap_err(), Rejected::Quaternion);
        g.pose.orientation.z = f64::NAN;
        assert_eq!(goal(&g).unwrap_err(), Rejected::Number);
    }
}
