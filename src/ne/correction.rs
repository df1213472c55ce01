//! Applying the NE gains to a precomputed solution.
//!
//! Two modes: `Paper` is Algorithm 1 — δx₀ = x_actual − x_predicted is
//! propagated with the linearized model, δxᵢ₊₁ = Aᵢδxᵢ + Bᵢδuᵢ, and
//! u = u*ᵢ + δuᵢ with δuᵢ = −Kᵢδxᵢ; `Feedback` (beyond the paper) measures
//! δx = x_measured − x*(τ) at every fast-loop tick.

use super::Gains;
use crate::ocp::Solution;
use nalgebra::SVector;

/// How the fast loop corrects the precomputed input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Correction {
    /// Apply u* as computed (the paper's "unmodified" method, ref. [5]).
    None,
    /// Algorithm 1: open-loop propagation of δx from δx₀.
    Paper,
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

/// x*(τ) at `frac` ∈ [0, 1) of grid step `i`, interpolated linearly between
/// the grid nodes (the feedback mode's reference between nodes).
pub fn nominal_state<const NX: usize, const NU: usize>(
    sol: &Solution<NX, NU>,
    i: usize,
    frac: f64,
) -> SVector<f64, NX> {
    sol.x[i] + (sol.x[i + 1] - sol.x[i]) * frac
}
