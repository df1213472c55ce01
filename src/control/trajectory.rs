//! A time-stamped reference: set points (t, pₓ, p_y) interpolated linearly,
//! held at the last row, or looped.
//!
//! It is a fixed-capacity `Copy` table, not an `Arc`'d one: it travels
//! inside every plan as the waypoints do, so the fast thread reads it
//! without a lock or an allocation and never frees one (dropping the last
//! `Arc` of a table there would). The price is a bounded length,
//! [`MAX_TRAJECTORY_ROWS`], and some 24 KB copied with each plan.

use nalgebra::Vector2;

/// Most rows a trajectory holds: at 0.05 s apart, 50 s of path.
pub const MAX_TRAJECTORY_ROWS: usize = 1000;

/// Rows (t, a, b), t strictly increasing, from the reference's start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trajectory {
    rows: [[f64; 3]; MAX_TRAJECTORY_ROWS],
    len: usize,
    looped: bool,
}

/// Why rows make no trajectory (the CSV reader names the line).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// No row at all.
    #[error("no rows: a trajectory needs at least one")]
    Empty,
    /// More rows than the table holds.
    #[error("{0} rows; at most {MAX_TRAJECTORY_ROWS}")]
    TooManyRows(usize),
    /// A number that is NaN or infinite, at (row, column).
    #[error("row {row}: column {column} is {value}, not a finite number")]
    NotFinite {
        /// 0-based row.
        row: usize,
        /// 0-based column (t is 0).
        column: usize,
        /// The value.
        value: f64,
    },
    /// A time not after the one before.
    #[error("row {row}: t = {t} is not after the previous row's t = {previous}")]
    NotIncreasing {
        /// 0-based row.
        row: usize,
        /// Its t.
        t: f64,
        /// The row before's.
        previous: f64,
    },
}

impl Trajectory {
    /// The table of `rows`; `looped`: after the last row it starts again
    /// from the first, a period of t_last − t_first later.
    pub fn new(rows: &[[f64; 3]], looped: bool) -> Result<Self, TrajectoryError> {
        if rows.is_empty() {
            return Err(TrajectoryError::Empty);
        }
        if rows.len() > MAX_TRAJECTORY_ROWS {
            return Err(TrajectoryError::TooManyRows(rows.len()));
        }
        for (row, r) in rows.iter().enumerate() {
            if let Some(column) = r.iter().position(|v| !v.is_finite()) {
                return Err(TrajectoryError::NotFinite {
                    row,
                    column,
                    value: r[column],
                });
            }
            if row > 0 && r[0] <= rows[row - 1][0] {
                return Err(TrajectoryError::NotIncreasing {
                    row,
                    t: r[0],
                    previous: rows[row - 1][0],
                });
            }
        }
        let mut table = Self {
            rows: [[0.0; 3]; MAX_TRAJECTORY_ROWS],
            len: rows.len(),
            looped,
        };
        table.rows[..rows.len()].copy_from_slice(rows);
        Ok(table)
    }

    /// The rows.
    pub fn rows(&self) -> &[[f64; 3]] {
        &self.rows[..self.len]
    }

    /// True when it loops.
    pub fn looped(&self) -> bool {
        self.looped
    }

    /// The set point at `t` s from the reference's start: the first row's
    /// before it, linear between rows, then the last row's (or, looped, the
    /// same time a whole number of periods earlier). Called on the fast
    /// thread: a binary search, no allocation.
    pub fn at(&self, t: f64) -> Vector2<f64> {
        let rows = self.rows();
        let (first, last) = (rows[0][0], rows[self.len - 1][0]);
        let period = last - first;
        let t = if self.looped && period > 0.0 && t > last {
            first + (t - first).rem_euclid(period)
        } else {
            t
        };
        let point = |r: &[f64; 3]| Vector2::new(r[1], r[2]);
        if t <= first {
            return point(&rows[0]);
        }
        if t >= last {
            return point(&rows[self.len - 1]);
        }
        // The first row after t: rows[i - 1].t ≤ t < rows[i].t.
        let i = rows.partition_point(|r| r[0] <= t);
        let (a, b) = (&rows[i - 1], &rows[i]);
        let s = (t - a[0]) / (b[0] - a[0]);
        point(a) + (point(b) - point(a)) * s
    }
}

/// The per-stage reference of a plan starting at tick `start`: a trajectory's
/// set point at each stage's time τᵢ = t_k + iΔ, lifted to its rest state,
/// so the plan previews it. A waypoint schedule is held over the horizon at
/// its value at t_k (a plan is solved for the waypoint in force at its start,
/// and its closed-loop costs are the paper's).
pub(super) fn stage_reference<D, C, const NX: usize, const NU: usize>(
    problem: &mut crate::ocp::Problem<D, C, NX, NU>,
    lc: &super::LoopConfig<NX, NU>,
    reference: &super::Reference,
    start: u64,
) {
    if !reference.previews() {
        problem.reference.hold();
        return;
    }
    let (t0, dt) = (lc.grid.time(start), lc.grid.grid_step);
    problem
        .reference
        .moving(|i| (lc.lift)(&reference.at(t0 + i as f64 * dt)));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_interpolated_then_held_or_looped() {
        let rows = [[0.0, 0.0, 0.0], [2.0, 1.0, -2.0], [4.0, 0.0, 0.0]];
        let held = Trajectory::new(&rows, false).unwrap();
        assert_eq!(held.at(-1.0), Vector2::new(0.0, 0.0));
        assert_eq!(held.at(1.0), Vector2::new(0.5, -1.0));
        assert_eq!(held.at(2.0), Vector2::new(1.0, -2.0));
        assert_eq!(held.at(3.5), Vector2::new(0.25, -0.5));
        assert_eq!(held.at(9.0), Vector2::new(0.0, 0.0));
        let looped = Trajectory::new(&rows, true).unwrap();
        // 5 s is 1 s into the second period of 4 s.
        assert_eq!(looped.at(5.0), Vector2::new(0.5, -1.0));
        assert_eq!(looped.at(10.0), Vector2::new(1.0, -2.0));
    }

    #[test]
    fn bad_rows_are_refused_with_the_row_at_fault() {
        assert_eq!(Trajectory::new(&[], false), Err(TrajectoryError::Empty));
        assert_eq!(
            Trajectory::new(&[[0.0, 1.0, 1.0], [0.0, 2.0, 2.0]], false),
            Err(TrajectoryError::NotIncreasing {
                row: 1,
                t: 0.0,
                previous: 0.0
            })
        );
        let nan = Trajectory::new(&[[0.0, 1.0, 1.0], [1.0, 2.0, f64::NAN]], false).unwrap_err();
        assert!(matches!(
            nan,
            TrajectoryError::NotFinite {
                row: 1,
                column: 2,
                ..
            }
        ));
        let many: Vec<[f64; 3]> = (0..=MAX_TRAJECTORY_ROWS)
            .map(|i| [i as f64, 0.0, 0.0])
            .collect();
        assert_eq!(
            Trajectory::new(&many, false),
            Err(TrajectoryError::TooManyRows(MAX_TRAJECTORY_ROWS + 1))
        );
    }
}
