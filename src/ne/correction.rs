//! Applying the NE gains to a precomputed solution.
//!
//! Two modes: `Propagated` is Algorithm 1 (strategy `modified`) — δx₀ = x_actual − x_predicted is
//! propagated with the linearized model, δxᵢ₊₁ = Aᵢδxᵢ + Bᵢδuᵢ, and
//! u = u*ᵢ + δuᵢ with δuᵢ = −Kᵢδxᵢ; `Feedback` (beyond the paper) measures
//! δx = x_measured − x*(τ) at every fast-loop tick.

use super::Gains;
use crate::ocp::Solution;
use nalgebra::SVector;

/// How the fast loop corrects the precomputed input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Correction {
    /// Apply u* as computed (the paper's "unmodified" method, ref. \[5\]).
    None,
    /// Algorithm 1 (strategy `modified`): open-loop propagation of δx from δx₀.
    Propagated,
    /// NE feedback at every tick around x*.
    Feedback,
}

/// δuᵢ = −Kᵢδxᵢ.
pub fn delta_u<const NX: usize, const NU: usize>(
    gains: &Gains<NX, NU>,
    i: usize,
    dx: &SVector<f64, NX>,
) -> SVector<f64, NU> {
    -(gains.k[i] * dx)
}

/// δxᵢ₊₁ = Aᵢδxᵢ + Bᵢδuᵢ with δuᵢ = −Kᵢδxᵢ: the perturbation one grid step on.
pub fn propagate<const NX: usize, const NU: usize>(
    gains: &Gains<NX, NU>,
    i: usize,
    dx: &SVector<f64, NX>,
) -> SVector<f64, NX> {
    gains.a[i] * dx + gains.b[i] * delta_u(gains, i, dx)
}

/// x*(τ) at `frac` ∈ [0, 1) of grid step `i`: the cubic Hermite interpolant
/// of the grid nodes with the model's slopes at both ends of the step,
/// `tangents[i]` = [f(x*ᵢ, u*ᵢ), f(x*ᵢ₊₁, u*ᵢ)].
///
/// With the input held over the step, the double integrator's nominal path is
/// quadratic in τ, so the interpolant is exact there (and O(Δ⁴) in general):
/// without a disturbance the feedback mode then sees δx = 0 between nodes too.
pub fn nominal_state<const NX: usize, const NU: usize>(
    sol: &Solution<NX, NU>,
    tangents: &[[SVector<f64, NX>; 2]],
    i: usize,
    frac: f64,
) -> SVector<f64, NX> {
    let s = frac;
    let (s2, s3) = (s * s, s * s * s);
    let [m0, m1] = &tangents[i];
    sol.x[i] * (2.0 * s3 - 3.0 * s2 + 1.0)
        + m0 * (sol.dt * (s3 - 2.0 * s2 + s))
        + sol.x[i + 1] * (3.0 * s2 - 2.0 * s3)
        + m1 * (sol.dt * (s3 - s2))
}
