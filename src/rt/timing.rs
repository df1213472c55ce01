//! The daemon's shared time base: where each thread's ticks fall on the clock.

use crate::control::Grid;

/// The daemon's time base: tick n of the plant is at `epoch + n·period`, tick
/// n of the fast loop half a period later, so that each tick reads the sample
/// of the same instant and the plant's next step holds the input just written
/// (the simulator's sample-and-hold, in wall-clock time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// CLOCK_MONOTONIC time of tick 0, ns.
    pub epoch_ns: u64,
    /// The tick period, ns (the grid's, rounded).
    pub period_ns: u64,
    /// The controller's time grid.
    pub grid: Grid,
}

impl Timing {
    /// Ticks of `grid` from `epoch_ns` on.
    pub fn new(epoch_ns: u64, grid: Grid) -> Self {
        Self {
            epoch_ns,
            period_ns: (grid.tick_period * 1e9).round() as u64,
            grid,
        }
    }
    /// Deadline of plant tick `n`.
    pub fn plant_deadline(&self, n: u64) -> u64 {
        self.epoch_ns + n * self.period_ns
    }
    /// Deadline of fast-loop tick `n`.
    pub fn fast_deadline(&self, n: u64) -> u64 {
        self.plant_deadline(n) + self.period_ns / 2
    }
}
