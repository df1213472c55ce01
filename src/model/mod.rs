//! Nominal models ẋ = f(x, u) used by the controller, and their derivatives.
//!
//! The NE sweep needs the Jacobians and the costate-weighted second derivatives
//! of the dynamics; models provide them analytically so that no finite
//! differences enter the solver. Dimensions are const generics, so every
//! vector and matrix on the hot path is stack-allocated.

pub mod auto;
pub mod auto_constraints;
mod cartpole;
mod double_integrator;
mod kinematic_unicycle;
mod paper_specs;
pub mod registry;
pub mod spec;
#[cfg(test)]
pub(crate) mod test_support;
mod unicycle;

pub use auto::Auto;
pub use cartpole::CartPole;
pub use double_integrator::DoubleIntegrator;
pub use kinematic_unicycle::KinematicUnicycle;
pub use registry::ModelInfo;
pub use spec::{ModelSpec, Parameter, Scalar, Var};
pub use unicycle::{Unicycle, UnicycleParams};

use nalgebra::{SMatrix, SVector};

/// Second derivatives of a costate-weighted function λᵀf(x, u), split into blocks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SecondOrder<const NX: usize, const NU: usize> {
    /// ∂²/∂x² block.
    pub xx: SMatrix<f64, NX, NX>,
    /// ∂²/∂u∂x block (rows: inputs, columns: states).
    pub ux: SMatrix<f64, NU, NX>,
    /// ∂²/∂u² block.
    pub uu: SMatrix<f64, NU, NU>,
}

impl<const NX: usize, const NU: usize> SecondOrder<NX, NU> {
    /// All blocks zero: the second derivatives of a linear map.
    pub fn zeros() -> Self {
        Self {
            xx: SMatrix::zeros(),
            ux: SMatrix::zeros(),
            uu: SMatrix::zeros(),
        }
    }
}

/// A continuous-time model ẋ = f(x, u) with analytic derivatives.
pub trait Model<const NX: usize, const NU: usize> {
    /// Names of the state components, as they appear in CSV headers.
    fn state_names(&self) -> [&'static str; NX];
    /// Names of the input components, as they appear in CSV headers.
    fn input_names(&self) -> [&'static str; NU];
    /// The output point (pₓ, ṗₓ, p_y, ṗ_y) the cost is on, at `x`.
    fn output_point(&self, x: &SVector<f64, NX>) -> nalgebra::Vector4<f64>;
    /// The vector field f(x, u).
    fn f(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX>;
    /// ∂f/∂x.
    fn f_x(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SMatrix<f64, NX, NX>;
    /// ∂f/∂u.
    fn f_u(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SMatrix<f64, NX, NU>;
    /// (f, ∂f/∂x, ∂f/∂u) at once, for models that share work between them.
    fn f_and_jacobians(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SVector<f64, NX>, SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
        (self.f(x, u), self.f_x(x, u), self.f_u(x, u))
    }
    /// Σⱼ λⱼ ∇²fⱼ(x, u): the costate-weighted second derivatives that enter the
    /// Hamiltonian's Hessian.
    fn weighted_hessian(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        lambda: &SVector<f64, NX>,
    ) -> SecondOrder<NX, NU>;
    /// Moves the coordinates' origin to `origin` (f is then evaluated at
    /// x + origin), for models planned on relative to a set point that is
    /// not a translation of the origin; the built-in paper models are
    /// translation invariant and ignore it.
    fn set_origin(&mut self, _origin: &SVector<f64, NX>) {}
}

/// A model that is linear, ẋ = A x + B u; its discretization is exact.
pub trait LinearModel<const NX: usize, const NU: usize>: Model<NX, NU> {
    /// The state matrix A.
    fn a(&self) -> SMatrix<f64, NX, NX>;
    /// The input matrix B.
    fn b(&self) -> SMatrix<f64, NX, NU>;
}

/// One classical Runge-Kutta step of ẋ = f(t, x) from (t, x) over `dt`.
///
/// The plants and the optimizer's prediction share it, so a prediction with a
/// perfect model reproduces the simulated plant to round-off.
pub fn rk4_step<const N: usize>(
    mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    x: &SVector<f64, N>,
    dt: f64,
) -> SVector<f64, N> {
    let k1 = f(t, x);
    let k2 = f(t + dt / 2.0, &(x + k1 * (dt / 2.0)));
    let k3 = f(t + dt / 2.0, &(x + k2 * (dt / 2.0)));
    let k4 = f(t + dt, &(x + k3 * dt));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
}
