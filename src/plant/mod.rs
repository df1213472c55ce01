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
