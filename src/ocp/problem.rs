//! Problem 1 of the paper on a grid of N steps.

use super::path_constraints::{PathConstraints, StagePenalty};
use super::{Cost, Discretization, StageReference};
use super::{Multipliers, StateBounds};
use crate::model::SecondOrder;
use nalgebra::{SMatrix, SVector};
use std::marker::PhantomData;

/// The box U = {u : lo ≤ u ≤ hi} of admissible inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputBounds<const NU: usize> {
    /// Lower bounds.
    pub lo: SVector<f64, NU>,
    /// Upper bounds.
    pub hi: SVector<f64, NU>,
}

impl<const NU: usize> InputBounds<NU> {
    /// The nearest point of U to `u`.
    pub fn clamp(&self, u: &SVector<f64, NU>) -> SVector<f64, NU> {
        u.zip_zip_map(&self.lo, &self.hi, |v, lo, hi| v.clamp(lo, hi))
    }

    /// True when `u` is in U, up to `tol`.
    pub fn contains(&self, u: &SVector<f64, NU>, tol: f64) -> bool {
        (0..NU).all(|i| u[i] >= self.lo[i] - tol && u[i] <= self.hi[i] + tol)
    }

    /// Which components of `u` sit on a bound (within `tol`): the active set.
    pub fn active(&self, u: &SVector<f64, NU>, tol: f64) -> [bool; NU] {
        std::array::from_fn(|i| u[i] <= self.lo[i] + tol || u[i] >= self.hi[i] - tol)
    }
}

/// min Σᵢ ℓ(xᵢ, uᵢ) + φ(x_N) subject to x_{i+1} = F(xᵢ, uᵢ), uᵢ ∈ U,
/// lo ≤ xᵢ ≤ hi for i ≥ 1, g(xᵢ, uᵢ) ≤ 0 for i < N, g_N(x_N) ≤ 0, x₀ given.
#[derive(Clone, Debug)]
pub struct Problem<D, C, const NX: usize, const NU: usize> {
    /// The dynamics on one grid step.
    pub dynamics: D,
    /// ℓ and φ.
    pub cost: C,
    /// N, the number of grid steps in the horizon.
    pub steps: usize,
    /// U, when the inputs are bounded.
    pub bounds: Option<InputBounds<NU>>,
    /// The state bounds, when the states are bounded.
    pub state_bounds: Option<StateBounds<NX>>,
    /// The path and terminal constraints, when the model declares any.
    pub constraints: Option<PathConstraints<NX, NU>>,
    /// The set point's rest state per stage, when it moves over the horizon.
    pub reference: StageReference<NX>,
    _dims: PhantomData<[(); NX]>,
}

impl<D: Discretization<NX, NU>, C: Cost<NX, NU>, const NX: usize, const NU: usize>
    Problem<D, C, NX, NU>
{
    /// An unconstrained problem over `steps` grid steps of `dynamics`.
    pub fn new(dynamics: D, cost: C, steps: usize) -> Self {
        Self {
            dynamics,
            cost,
            steps,
            bounds: None,
            state_bounds: None,
            constraints: None,
            reference: StageReference::new(steps),
            _dims: PhantomData,
        }
    }

    /// ℓᵢ(x, u): the stage cost relative to stage `i`'s reference.
    pub fn stage_cost(&self, i: usize, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> f64 {
        self.cost.stage(&self.reference.relative(i, x), u)
    }

    /// (ℓᵢₓ, ℓᵢ_u).
    pub fn stage_grad(
        &self,
        i: usize,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SVector<f64, NX>, SVector<f64, NU>) {
        self.cost.stage_grad(&self.reference.relative(i, x), u)
    }

    /// ℓᵢ's second derivatives.
    pub fn stage_hess(
        &self,
        i: usize,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> SecondOrder<NX, NU> {
        self.cost.stage_hess(&self.reference.relative(i, x), u)
    }

    /// (ℓᵢₓ, ℓᵢ_u, ℓᵢ's second derivatives) at once.
    pub fn stage_derivatives(
        &self,
        i: usize,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SVector<f64, NX>, SVector<f64, NU>, SecondOrder<NX, NU>) {
        self.cost
            .stage_derivatives(&self.reference.relative(i, x), u)
    }

    /// φ(x_N) relative to the last stage's reference.
    pub fn terminal_cost(&self, x: &SVector<f64, NX>) -> f64 {
        self.cost.terminal(&self.reference.relative(self.steps, x))
    }

    /// φₓ.
    pub fn terminal_grad(&self, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        self.cost
            .terminal_grad(&self.reference.relative(self.steps, x))
    }

    /// φₓₓ.
    pub fn terminal_hess(&self, x: &SVector<f64, NX>) -> SMatrix<f64, NX, NX> {
        self.cost
            .terminal_hess(&self.reference.relative(self.steps, x))
    }

    /// The same problem in coordinates relative to the set point's state
    /// `x_ref` (a no-op for a translation-invariant problem).
    pub fn retarget(&mut self, x_ref: &SVector<f64, NX>) {
        self.dynamics.retarget(x_ref);
        self.cost.retarget(x_ref);
        if let Some(sb) = &mut self.state_bounds {
            sb.retarget(x_ref);
        }
        if let Some(pc) = &mut self.constraints {
            pc.retarget(x_ref);
        }
    }

    /// The same problem with inputs restricted to `bounds`.
    pub fn with_bounds(mut self, bounds: Option<InputBounds<NU>>) -> Self {
        self.bounds = bounds;
        self
    }

    /// The same problem with states restricted to `bounds`.
    pub fn with_state_bounds(mut self, bounds: Option<StateBounds<NX>>) -> Self {
        self.state_bounds = bounds;
        self
    }

    /// The same problem with the path and terminal constraints `constraints`.
    pub fn with_constraints(mut self, constraints: Option<PathConstraints<NX, NU>>) -> Self {
        self.constraints = constraints;
        self
    }

    /// True when a solution carries multipliers: the states are bounded or
    /// the model declares constraints.
    pub fn has_multipliers(&self) -> bool {
        self.state_bounds.is_some() || self.constraints.is_some()
    }

    /// The constraints' penalty ψ at grid stage `i` (at `x`, with `u` before
    /// the last stage, the multipliers `nu`), when the problem has any
    /// there: the term every stage cost ℓ(xᵢ, uᵢ) and φ(x_N) carries
    /// besides its own. The state bounds count from x₁ on.
    pub fn penalty(
        &self,
        nu: &Multipliers<NX>,
        i: usize,
        x: &SVector<f64, NX>,
        u: Option<&SVector<f64, NU>>,
    ) -> Option<StagePenalty<NX, NU>> {
        let bounds = self.state_bounds.as_ref().filter(|_| i > 0);
        if bounds.is_none() && self.constraints.is_none() {
            return None;
        }
        let mut p = StagePenalty::zeros();
        if let Some(sb) = bounds {
            let psi = sb.penalty(x, &nu.lo[i], &nu.hi[i], nu.rho);
            p.value += psi.value;
            p.x += psi.grad;
            p.xx = nalgebra::SMatrix::from_diagonal(&psi.hess);
        }
        if let Some(pc) = &self.constraints {
            pc.add_penalty(i, self.steps, x, u, &nu.path[i], nu.rho, &mut p);
        }
        Some(p)
    }
}
