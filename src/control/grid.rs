//! The controller's time grid, derived once from the configuration.
//!
//! Three periods nest: the tick (the fast loop's period) divides the grid step
//! Δ (inputs are held over a step of the OCP), which divides the sampling
//! period h (one interval: one plan). Every driver and component reads them
//! from this one value, so no period is stored or recomputed anywhere else.

/// The tick period, grid step, sampling period and horizon, with the whole
/// numbers of ticks that relate them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// The tick period, seconds (`control.tick`).
    pub tick_period: f64,
    /// The grid step Δ, seconds (`ocp.step`).
    pub grid_step: f64,
    /// The sampling period h, seconds (`control.sampling_period`).
    pub sampling_period: f64,
    /// The horizon T, seconds (`ocp.horizon`).
    pub horizon: f64,
    /// Ticks per grid step, Δ / tick.
    pub ticks_per_step: u64,
    /// Ticks per interval, h / tick.
    pub ticks_per_interval: u64,
    /// Grid steps N in the horizon, T / Δ.
    pub steps: usize,
}

impl Grid {
    /// The time of tick `tick`, seconds.
    pub fn time(&self, tick: u64) -> f64 {
        tick as f64 * self.tick_period
    }

    /// The first tick of interval `k` (t_k).
    pub fn interval_start(&self, k: u64) -> u64 {
        k * self.ticks_per_interval
    }

    /// The interval that tick `tick` belongs to.
    pub fn interval_of(&self, tick: u64) -> u64 {
        tick / self.ticks_per_interval
    }

    /// Grid steps per interval: how far a warm start shifts the previous plan.
    pub fn steps_per_interval(&self) -> usize {
        (self.ticks_per_interval / self.ticks_per_step) as usize
    }

    /// Grid step and fraction within it of `tick`, for a plan starting at `start`.
    pub fn locate(&self, start: u64, tick: u64) -> (usize, f64) {
        let offset = tick - start;
        let step = (offset / self.ticks_per_step) as usize;
        let frac = (offset % self.ticks_per_step) as f64 / self.ticks_per_step as f64;
        (step, frac)
    }
}
