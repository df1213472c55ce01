//! The reference r(t) as data: set points visited in turn, each for a dwell,
//! or a trajectory ([`Trajectory`]) of time-stamped set points.
//!
//! It is a fixed-size `Copy` value, not a closure, so that a new one can
//! travel inside a plan: the optimizer solves for the reference it holds, the
//! plan carries it, and the fast loop's terminal law regulates to the
//! reference of the plan it follows. A reference changed while running (the
//! control socket, a reload) so reaches the fast thread only with the first
//! plan solved for it, at an interval boundary, without a lock or an
//! allocation on the fast thread.

use super::trajectory::Trajectory;
use nalgebra::{SVector, Vector2, Vector4};

/// Most waypoints a reference holds.
pub const MAX_WAYPOINTS: usize = 32;

/// The map from a set point in output coordinates (pₓ, 0, p_y, 0) to the
/// model's state at rest there (for the paper's model the identity). Called
/// on the fast thread: it must not allocate or block.
pub type Lift<const NX: usize> =
    std::sync::Arc<dyn Fn(&Vector4<f64>) -> SVector<f64, NX> + Send + Sync>;

/// Waypoints held `dwell` seconds each, cycling, from time `start`; none:
/// the origin. Or a trajectory, its t counted from `start`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    points: [Vector2<f64>; MAX_WAYPOINTS],
    len: usize,
    dwell: f64,
    start: f64,
    trajectory: Option<Trajectory>,
    chased: bool,
}

/// More waypoints than a reference holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0} waypoints; at most {MAX_WAYPOINTS}")]
pub struct TooManyWaypoints(pub usize);

impl Default for Reference {
    fn default() -> Self {
        Self {
            points: [Vector2::zeros(); MAX_WAYPOINTS],
            len: 0,
            dwell: 1.0,
            start: 0.0,
            trajectory: None,
            chased: false,
        }
    }
}

impl Reference {
    /// `waypoints`, `dwell` seconds each (dwell > 0, checked by the caller),
    /// from t = 0.
    pub fn new(waypoints: &[Vector2<f64>], dwell: f64) -> Result<Self, TooManyWaypoints> {
        if waypoints.len() > MAX_WAYPOINTS {
            return Err(TooManyWaypoints(waypoints.len()));
        }
        let mut r = Self {
            dwell,
            len: waypoints.len(),
            ..Self::default()
        };
        r.points[..waypoints.len()].copy_from_slice(waypoints);
        Ok(r)
    }

    /// One set point, held for good.
    pub fn hold(p: Vector2<f64>) -> Self {
        Self::new(&[p], 1.0).expect("one waypoint fits")
    }

    /// The trajectory `t`, from t = 0 (no waypoints).
    pub fn following(t: Trajectory) -> Self {
        Self {
            trajectory: Some(t),
            ..Self::default()
        }
    }

    /// The trajectory it follows, if it is one.
    pub fn trajectory(&self) -> Option<&Trajectory> {
        self.trajectory.as_ref()
    }

    /// True when the set point moves between a plan's stages: a trajectory
    /// is previewed over the horizon, stage by stage. A waypoint schedule
    /// is not: each plan is solved for the waypoint at its start, and the
    /// next waypoint is taken up by the plans that start in its dwell.
    pub fn previews(&self) -> bool {
        self.trajectory.is_some() && !self.chased
    }

    /// The same reference not previewed: each plan is solved for its value
    /// at the plan's start, held over the horizon, as a set point moved
    /// every sampling period would be. What preview is measured against.
    pub fn chased(self) -> Self {
        Self {
            chased: true,
            ..self
        }
    }

    /// The first set point: the trajectory's first row, or the first
    /// waypoint (None: no waypoint, the origin).
    pub fn first_point(&self) -> Option<Vector2<f64>> {
        match &self.trajectory {
            Some(t) => Some(t.at(f64::NEG_INFINITY)),
            None => self.waypoints().first().copied(),
        }
    }

    /// The same schedule with its first waypoint starting at `start` (s).
    pub fn starting_at(self, start: f64) -> Self {
        Self { start, ..self }
    }

    /// The waypoints.
    pub fn waypoints(&self) -> &[Vector2<f64>] {
        &self.points[..self.len]
    }

    /// Seconds at each waypoint.
    pub fn dwell(&self) -> f64 {
        self.dwell
    }

    /// When waypoint 0 starts, s.
    pub fn start(&self) -> f64 {
        self.start
    }

    /// The set point (pₓ, 0, p_y, 0) at time `t` (before `start`: the first).
    pub fn at(&self, t: f64) -> Vector4<f64> {
        if let Some(tr) = &self.trajectory {
            let p = tr.at(t - self.start);
            return Vector4::new(p[0], 0.0, p[1], 0.0);
        }
        if self.len == 0 {
            return Vector4::zeros();
        }
        let i = (((t - self.start) / self.dwell).floor().max(0.0) as usize) % self.len;
        let p = self.points[i];
        Vector4::new(p[0], 0.0, p[1], 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waypoints_cycle_from_the_start_time() {
        let pts = [Vector2::new(1.0, 0.0), Vector2::new(0.0, 2.0)];
        let r = Reference::new(&pts, 4.0).unwrap().starting_at(10.0);
        // Before the start: the first waypoint; then 4 s each, cycling.
        assert_eq!(r.at(3.0), Vector4::new(1.0, 0.0, 0.0, 0.0));
        assert_eq!(r.at(13.9), Vector4::new(1.0, 0.0, 0.0, 0.0));
        assert_eq!(r.at(14.0), Vector4::new(0.0, 0.0, 2.0, 0.0));
        assert_eq!(r.at(18.5), Vector4::new(1.0, 0.0, 0.0, 0.0));
        assert_eq!(Reference::default().at(5.0), Vector4::zeros());
        let many = vec![Vector2::zeros(); MAX_WAYPOINTS + 1];
        assert_eq!(
            Reference::new(&many, 1.0),
            Err(TooManyWaypoints(MAX_WAYPOINTS + 1))
        );
    }
}
