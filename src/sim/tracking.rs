//! Whether the robot got there: the tracking error of the regulated point at
//! the end of each dwell, measured on the rows the run records.
//!
//! The regulated point is the output point (`x1`, `x3`) for every model: the
//! double integrator's state is the output point, and the unicycle's record
//! carries it as its own columns `x1..x4` too. It is measured on the very
//! rows written to `--out`, so that the printed errors are what the CSV says.

use std::collections::VecDeque;

/// The columns of the regulated point, in the record.
pub const REGULATED: [&str; 2] = ["x1", "x3"];
/// The columns of the set point, in the record.
pub const SET_POINT: [&str; 2] = ["r_x", "r_y"];
/// Dwell ends kept, the latest: a cycling schedule over a long run would
/// otherwise grow without bound.
pub const KEPT: usize = 8;

/// The regulated point's distance to its set point at the last tick of a
/// dwell (just before the set point changed, or at the end of the run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DwellEnd {
    /// The set point (r_x, r_y) of the dwell.
    pub set_point: [f64; 2],
    /// The time of its last tick, s.
    pub t: f64,
    /// |(x1, x3) − (r_x, r_y)| at that tick.
    pub error: f64,
    /// True for the dwell the run ended in.
    pub last: bool,
}

/// What the run's rows said about tracking.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrackingReport {
    /// The tracking error over the run's ticks, for every model.
    pub error: TrackingError,
    /// The latest dwell ends, at most [`KEPT`], in time order; the last one
    /// is the run's final error.
    pub ends: Vec<DwellEnd>,
    /// Earlier dwell ends not kept.
    pub earlier: u64,
    /// The largest error of the earlier dwell ends not kept.
    pub earlier_max_error: f64,
}

/// The tracking error: at each tick, the distance in the plane between the
/// regulated point (the model's [`crate::model::Model::output_point`]:
/// the double integrator's x1, x3, the unicycles' point ahead, a named
/// model's point) and the reference in force at that same tick, r(t) (a
/// waypoint's, or the trajectory's interpolated value).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingError {
    /// √(mean of the squared distance over the ticks), m.
    pub rms: f64,
    /// The largest distance, m.
    pub max: f64,
    /// Ticks measured.
    pub ticks: u64,
    sum_sq: f64,
}

impl TrackingError {
    /// One tick's distance `e`.
    pub fn observe(&mut self, e: f64) {
        self.ticks += 1;
        self.sum_sq += e * e;
        self.max = self.max.max(e);
        self.rms = (self.sum_sq / self.ticks as f64).sqrt();
    }
}

/// Watches rows for the set point and the regulated point.
#[derive(Debug, Default)]
pub struct Tracking {
    /// Column indices of t, x1, x3, r_x, r_y (None: the record lacks one).
    columns: Option<[usize; 5]>,
    current: Option<DwellEnd>,
    report: TrackingReport,
    kept: VecDeque<DwellEnd>,
}

impl Tracking {
    /// Watching rows with these column names.
    pub fn new(names: &[&str]) -> Self {
        let at = |n: &str| names.iter().position(|c| *c == n);
        let columns = (|| {
            Some([
                at("t")?,
                at(REGULATED[0])?,
                at(REGULATED[1])?,
                at(SET_POINT[0])?,
                at(SET_POINT[1])?,
            ])
        })();
        Self {
            columns,
            ..Self::default()
        }
    }

    /// One row: a new set point closes the dwell before it.
    pub fn observe(&mut self, row: &[f64]) {
        let Some([t, x, y, rx, ry]) = self.columns else {
            return;
        };
        let set_point = [row[rx], row[ry]];
        let now = DwellEnd {
            set_point,
            t: row[t],
            error: (row[x] - set_point[0]).hypot(row[y] - set_point[1]),
            last: false,
        };
        if let Some(prev) = self.current
            && prev.set_point != set_point
        {
            self.keep(prev);
        }
        self.current = Some(now);
    }

    fn keep(&mut self, end: DwellEnd) {
        if self.kept.len() == KEPT
            && let Some(old) = self.kept.pop_front()
        {
            self.report.earlier += 1;
            self.report.earlier_max_error = self.report.earlier_max_error.max(old.error);
        }
        self.kept.push_back(end);
    }

    /// One tick's distance between the regulated point and r(t).
    pub fn error(&mut self, e: f64) {
        self.report.error.observe(e);
    }

    /// The report, the run's last row closing the last dwell.
    pub fn finish(mut self) -> TrackingReport {
        if let Some(end) = self.current.take() {
            self.keep(DwellEnd { last: true, ..end });
        }
        self.report.ends = self.kept.into_iter().collect();
        self.report
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_set_point_change_closes_a_dwell() {
        let mut tr = Tracking::new(&["t", "x1", "x2", "x3", "x4", "r_x", "r_y"]);
        tr.observe(&[0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        tr.observe(&[0.1, 0.7, 0.0, 0.4, 0.0, 1.0, 0.0]);
        tr.observe(&[0.2, 0.9, 0.0, 0.0, 0.0, 0.0, 2.0]);
        tr.observe(&[0.3, 0.0, 0.0, 2.5, 0.0, 0.0, 2.0]);
        let r = tr.finish();
        assert_eq!(r.earlier, 0);
        assert_eq!(r.ends.len(), 2);
        assert_eq!(r.ends[0].set_point, [1.0, 0.0]);
        assert_eq!(r.ends[0].t, 0.1);
        assert!((r.ends[0].error - 0.5).abs() < 1e-12);
        assert!(!r.ends[0].last);
        assert_eq!(r.ends[1].set_point, [0.0, 2.0]);
        assert!((r.ends[1].error - 0.5).abs() < 1e-12);
        assert!(r.ends[1].last);
    }

    #[test]
    fn the_error_is_the_root_mean_square_and_the_largest_distance() {
        let mut tr = Tracking::new(&["t"]);
        for e in [3.0, 4.0, 0.0, 5.0] {
            tr.error(e);
        }
        let r = tr.finish().error;
        // √((9 + 16 + 0 + 25) / 4) = √12.5.
        assert_eq!((r.rms, r.max, r.ticks), (12.5f64.sqrt(), 5.0, 4));
    }

    #[test]
    fn only_the_latest_dwells_are_kept() {
        let mut tr = Tracking::new(&["t", "x1", "x3", "r_x", "r_y"]);
        for i in 0..(KEPT + 3) {
            tr.observe(&[i as f64, i as f64 + 1.0, 0.0, i as f64, 0.0]);
        }
        let r = tr.finish();
        assert_eq!(r.ends.len(), KEPT);
        assert_eq!(r.earlier, 3);
        assert_eq!(r.earlier_max_error, 1.0);
        assert_eq!(r.ends[KEPT - 1].set_point, [(KEPT + 2) as f64, 0.0]);
    }

    #[test]
    fn a_record_without_the_output_point_reports_no_dwell() {
        let mut tr = Tracking::new(&["t", "x", "y", "r_x", "r_y"]);
        tr.observe(&[0.0, 1.0, 1.0, 0.0, 0.0]);
        assert_eq!(tr.finish(), TrackingReport::default());
    }
}
