//! The frames rhcd has heard of on `/tf` and `/tf_static`, in the plane:
//! the newest transform of each (parent, child) pair, and the chain of them
//! that links one frame to another (`map` → `odom`, as a localizer
//! publishes it), so that a goal in a user's frame is taken in the
//! odometry's. Kept on the ROS 2 link thread, never the fast loop's.
//!
//! The buffer is bounded: at most [`MAX_TRANSFORMS`] pairs, frame names of
//! at most [`MAX_FRAME_BYTES`] bytes. Anyone on the domain may publish on
//! `/tf`, and a flood of transforms between new frame names must not grow
//! memory without bound: once full, a pair not yet kept is refused, and the
//! pairs kept (the ones a goal may be using) stay, updated as they come.
//!
//! Only the newest transform of a pair is kept, whatever its stamp: a goal
//! is taken when it arrives, as tf2's lookups "at the latest time" (what
//! RViz and Nav2 do for a goal) take it.

use super::msg::TransformStamped;
use super::state::{MAX_MAGNITUDE, Rejected, yaw};
use std::f64::consts::PI;

/// The most (parent, child) pairs kept: a robot's whole tree (its links
/// from robot_state_publisher, the odometry and the map) is some tens.
pub const MAX_TRANSFORMS: usize = 256;
/// The longest frame name kept, bytes.
pub const MAX_FRAME_BYTES: usize = 256;

/// A pose in the plane: a frame's origin (x, y), m, and heading, rad, in
/// another frame; or a point with a heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose2 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// The heading about z, in (−π, π].
    pub yaw: f64,
}

/// An angle in (−π, π].
fn wrap(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w == -PI { PI } else { w }
}

impl Pose2 {
    /// The frame itself.
    pub const IDENTITY: Pose2 = Pose2 {
        x: 0.0,
        y: 0.0,
        yaw: 0.0,
    };

    /// `p`, given in the frame this pose is of, in the frame this pose is
    /// given in: with `self` = B in A and `p` = C in B, C in A.
    pub fn then(&self, p: &Pose2) -> Pose2 {
        let (s, c) = self.yaw.sin_cos();
        Pose2 {
            x: self.x + c * p.x - s * p.y,
            y: self.y + s * p.x + c * p.y,
            yaw: wrap(self.yaw + p.yaw),
        }
    }

    /// With `self` = B in A, A in B.
    pub fn inverse(&self) -> Pose2 {
        let (s, c) = self.yaw.sin_cos();
        Pose2 {
            x: -(c * self.x + s * self.y),
            y: s * self.x - c * self.y,
            yaw: wrap(-self.yaw),
        }
    }
}

/// Why a transform was not kept.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TfRefused {
    /// Its translation or rotation, as a state's would be.
    #[error("{0}")]
    Numbers(Rejected),
    /// A frame name empty, longer than [`MAX_FRAME_BYTES`], or the same for
    /// parent and child.
    #[error(
        "a frame name is empty, longer than {} bytes, or both its header.frame_id and child_frame_id",
        MAX_FRAME_BYTES
    )]
    Name,
    /// [`MAX_TRANSFORMS`] pairs are kept already.
    #[error(
        "{} pairs of frames are kept already: a new pair is refused, the kept ones stay",
        MAX_TRANSFORMS
    )]
    Full,
}

impl TfRefused {
    /// One bit per kind, for logging each kind once.
    pub fn bit(&self) -> u32 {
        match self {
            TfRefused::Numbers(r) => r.bit(),
            TfRefused::Name => 1 << 29,
            TfRefused::Full => 1 << 30,
        }
    }
}

struct Kept {
    parent: String,
    child: String,
    /// The child in the parent.
    pose: Pose2,
}

/// The newest transform of each (parent, child) pair heard.
pub struct TfBuffer {
    kept: Vec<Kept>,
}

impl Default for TfBuffer {
    fn default() -> Self {
        Self::new()
    }
}

fn sane(v: f64) -> Result<f64, TfRefused> {
    if v.is_finite() && v.abs() <= MAX_MAGNITUDE {
        Ok(v)
    } else {
        Err(TfRefused::Numbers(Rejected::Number))
    }
}

impl TfBuffer {
    /// An empty buffer, its room for [`MAX_TRANSFORMS`] pairs taken now.
    pub fn new() -> Self {
        Self {
            kept: Vec::with_capacity(MAX_TRANSFORMS),
        }
    }

    /// How many pairs are kept.
    pub fn len(&self) -> usize {
        self.kept.len()
    }

    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.kept.is_empty()
    }

    /// Keeps `t` as its pair's newest, or says why not: x, y and the yaw
    /// of its rotation are what the plane needs (z, roll and pitch are not
    /// read).
    pub fn insert(&mut self, t: &TransformStamped) -> Result<(), TfRefused> {
        let (parent, child) = (t.header.frame_id.as_str(), t.child_frame_id.as_str());
        let named = |f: &str| !f.is_empty() && f.len() <= MAX_FRAME_BYTES;
        if !named(parent) || !named(child) || parent == child {
            return Err(TfRefused::Name);
        }
        let (p, q) = (&t.transform.translation, &t.transform.rotation);
        let pose = Pose2 {
            x: sane(p.x)?,
            y: sane(p.y)?,
            yaw: yaw(q.x, q.y, q.z, q.w).map_err(TfRefused::Numbers)?,
        };
        if let Some(k) = self
            .kept
            .iter_mut()
            .find(|k| k.parent == parent && k.child == child)
        {
            k.pose = pose;
            return Ok(());
        }
        if self.kept.len() >= MAX_TRANSFORMS {
            return Err(TfRefused::Full);
        }
        self.kept.push(Kept {
            parent: parent.into(),
            child: child.into(),
            pose,
        });
        Ok(())
    }

    /// The frame `source` in the frame `target`, through the fewest
    /// transforms kept (each taken either way); None when no chain links
    /// them. A frame is itself in itself.
    pub fn lookup(&self, target: &str, source: &str) -> Option<Pose2> {
        if target == source {
            return Some(Pose2::IDENTITY);
        }
        // Breadth first from `source`: each frame reached with `source` in
        // it. Every frame is reached once, so a cycle ends.
        let mut reached: Vec<(&str, Pose2)> = vec![(source, Pose2::IDENTITY)];
        let mut next = 0;
        while next < reached.len() {
            let (at, source_in_at) = reached[next];
            next += 1;
            for k in &self.kept {
                let (to, at_in_to) = if k.child == at {
                    (k.parent.as_str(), k.pose)
                } else if k.parent == at {
                    (k.child.as_str(), k.pose.inverse())
                } else {
                    continue;
                };
                if reached.iter().any(|(f, _)| *f == to) {
                    continue;
                }
                let source_in_to = at_in_to.then(&source_in_at);
                if to == target {
                    return Some(source_in_to);
                }
                reached.push((to, source_in_to));
            }
        }
        None
    }
}
