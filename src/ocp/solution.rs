//! A solution of the OCP on its grid: states, inputs and costates.

use super::{Cost, Discretization, Multipliers, Problem};
use nalgebra::SVector;

/// x*, u*, the costates λ* and the state bounds' multipliers ν* on the
/// grid τᵢ = iΔ.
///
/// Preallocated for a fixed N and reused: solvers write into it in place.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution<const NX: usize, const NU: usize> {
    /// Grid step Δ.
    pub dt: f64,
    /// x*₀ … x*_N.
    pub x: Vec<SVector<f64, NX>>,
    /// u*₀ … u*_{N−1}, each held over its step.
    pub u: Vec<SVector<f64, NU>>,
    /// λ*₀ … λ*_N with λ_N = φₓ(x_N) and λᵢ = ∂Hᵢ/∂xᵢ.
    pub lambda: Vec<SVector<f64, NX>>,
    /// The state bounds' multipliers (zero when the states are unbounded).
    pub nu: Multipliers<NX>,
}

impl<const NX: usize, const NU: usize> Solution<NX, NU> {
    /// A zero solution with room for `steps` grid steps.
    pub fn zeros(steps: usize, dt: f64) -> Self {
        Self {
            dt,
            x: vec![SVector::zeros(); steps + 1],
            u: vec![SVector::zeros(); steps],
            lambda: vec![SVector::zeros(); steps + 1],
            nu: Multipliers::zeros(steps + 1),
        }
    }

    /// N, the number of grid steps.
    pub fn steps(&self) -> usize {
        self.u.len()
    }

    /// Rolls the dynamics forward from x₀ = `self.x[0]` under the stored inputs.
    pub fn roll_out<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &mut self,
        problem: &Problem<D, C, NX, NU>,
    ) {
        for i in 0..self.steps() {
            self.x[i + 1] = problem.dynamics.transition(&self.x[i], &self.u[i]);
        }
    }

    /// Fills the costates by the adjoint recursion λ_N = φₓ(x_N),
    /// λᵢ = ℓₓ(xᵢ, uᵢ) + Fₓᵢᵀ λᵢ₊₁ along the stored x and u (ℓ and φ with
    /// the constraints' penalty, whose slope is their multiplier).
    pub fn fill_costates<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &mut self,
        problem: &Problem<D, C, NX, NU>,
    ) {
        let n = self.steps();
        self.lambda[n] = self.terminal_grad(problem);
        for i in (0..n).rev() {
            let (a, _) = problem.dynamics.jacobians(&self.x[i], &self.u[i]);
            let (mut l_x, _) = problem.stage_grad(i, &self.x[i], &self.u[i]);
            if let Some(p) = self.stage_penalty(problem, i) {
                l_x += p.x;
            }
            self.lambda[i] = l_x + a.transpose() * self.lambda[i + 1];
        }
    }

    /// The largest |∂Hᵢ/∂uᵢ| = |ℓ_u + F_uᵀλᵢ₊₁| over the grid (ℓ with the
    /// constraints' penalty): zero at an optimum with no input on a bound.
    pub fn stationarity_residual<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
    ) -> f64 {
        (0..self.steps())
            .map(|i| {
                let (_, b) = problem.dynamics.jacobians(&self.x[i], &self.u[i]);
                let (_, mut l_u) = problem.stage_grad(i, &self.x[i], &self.u[i]);
                if let Some(p) = self.stage_penalty(problem, i) {
                    l_u += p.u;
                }
                (l_u + b.transpose() * self.lambda[i + 1]).amax()
            })
            .fold(0.0, f64::max)
    }

    /// J = Σ ℓ(xᵢ, uᵢ) + φ(x_N) of the stored trajectory, plus the
    /// constraints' penalty Σ ψ (zero on hard ones at a KKT point, the L1
    /// penalty of soft ones).
    pub fn cost<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
    ) -> f64 {
        let n = self.steps();
        let stages: f64 = (0..n)
            .map(|i| problem.stage_cost(i, &self.x[i], &self.u[i]))
            .sum();
        let penalty: f64 = (0..=n)
            .filter_map(|i| self.stage_penalty(problem, i))
            .map(|psi| psi.value)
            .sum();
        stages + problem.terminal_cost(&self.x[n]) + penalty
    }

    /// True when every stored number is finite.
    pub fn is_finite(&self) -> bool {
        self.x.iter().all(|v| v.iter().all(|c| c.is_finite()))
            && self.u.iter().all(|v| v.iter().all(|c| c.is_finite()))
    }

    /// Copies `other` into `self` without allocating (same N).
    pub fn copy_from(&mut self, other: &Self) {
        self.dt = other.dt;
        self.x.copy_from_slice(&other.x);
        self.u.copy_from_slice(&other.u);
        self.lambda.copy_from_slice(&other.lambda);
        self.nu.copy_from(&other.nu);
    }
}
