//! The simulated "real system": a model plus a disturbance g(t, x, u),
//! integrated by RK4 (paper eq. 16).
//!
//! Plants present their state in the controller's coordinates (for the
//! unicycle, its output point) and take the controller's input; a plant with
//! more states or other actuators converts at every fast-loop tick.

mod disturbance;
mod double_integrator;
mod named;
mod unicycle;

pub use disturbance::Disturbance;
pub use double_integrator::DoubleIntegratorPlant;
pub use named::NamedPlant;
pub use unicycle::{
    Direct, DirectUnicyclePlant, Harness, HarnessedUnicycle, Linearized, UnicyclePlant,
};

use nalgebra::SVector;

/// A simulated plant seen through the controller's coordinates.
pub trait Plant<const NX: usize, const NU: usize> {
    /// The measured state, in controller coordinates.
    fn measure(&self) -> SVector<f64, NX>;
    /// Integrates over [t, t + dt] with the input `u` held (a plant with its
    /// own actuators converts `u` once, at t, from the state measured then).
    fn advance(&mut self, t: f64, dt: f64, u: &SVector<f64, NU>);
    /// Names of the plant's own states and actuator inputs, beyond the
    /// controller's coordinates (empty when they coincide).
    fn own_names(&self) -> &'static [&'static str];
    /// Appends the plant's own states, in the order of `own_names`.
    fn write_own_state(&self, out: &mut Vec<f64>);
    /// Appends the actuator inputs of the last `advance`, after the states in
    /// `own_names`.
    fn write_own_input(&self, out: &mut Vec<f64>);
    /// The largest |g| seen so far (Proposition 1's b).
    fn max_disturbance(&self) -> f64;
    /// The same robot, its disturbance included (what perturbs a closed
    /// loop that is unstable), placed at the controller's state `x` (a
    /// trial predicts the closed loop on it), or None when it cannot be
    /// placed.
    fn twin(&self, _x: &SVector<f64, NX>) -> Option<Box<dyn Plant<NX, NU> + Send>> {
        None
    }
}

/// When a plant of `rate` states a second (None: one a tick of
/// `tick_period` s) has a state for the fast loop: at tick 0, and at each
/// tick that starts a new period of the rate. The in-process plant, the
/// simulator and `rhcd plant` share it, so that a declared rate means the
/// same samples in all three.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleClock {
    /// Periods of the rate per tick (None: every tick samples).
    per_tick: Option<f64>,
}

impl SampleClock {
    /// The clock of `rate` Hz at ticks of `tick_period` s.
    pub fn new(rate: Option<f64>, tick_period: f64) -> Self {
        Self {
            per_tick: rate.map(|r| r * tick_period),
        }
    }

    /// Whether a state is due at `to`, having been at `from` (before it):
    /// a period of the rate started in (from, to].
    pub fn due(&self, from: u64, to: u64) -> bool {
        let period = |n: u64| self.per_tick.map(|p| (n as f64 * p + 1e-9).floor());
        to == 0 || period(to) > period(from) || self.per_tick.is_none()
    }
}

#[cfg(test)]
mod tests {
    use super::SampleClock;

    #[test]
    fn a_fifty_hertz_clock_samples_every_twentieth_millisecond_tick() {
        let clock = SampleClock::new(Some(50.0), 0.001);
        let due: Vec<u64> = (1..=100).filter(|&n| clock.due(n - 1, n)).collect();
        assert_eq!(due, [20, 40, 60, 80, 100]);
        // A jump over several ticks (a late wake-up) samples once.
        assert!(clock.due(15, 45) && !clock.due(41, 59));
        assert!(clock.due(0, 0));
        let every = SampleClock::new(None, 0.001);
        assert!((1..50).all(|n| every.due(n - 1, n)));
    }
}
