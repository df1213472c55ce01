//! The state bounds' multipliers, a solution's duals beside its costates,
//! and what a solution does with them: their slopes in the costates, their
//! residual, their update (see [`super::StateBounds`] for the method).

use super::state_bounds::RHO_START;
use super::{Cost, Discretization, Problem, Solution};
use nalgebra::SVector;

/// The bounds' multipliers ν_lo, ν_hi ≥ 0 at the grid states x₀ … x_N (those
/// at x₀ stay zero) and the penalty ρ they go with: the dual variables of a
/// solution besides its costates.
#[derive(Clone, Debug, PartialEq)]
pub struct Multipliers<const NX: usize> {
    /// ν of the lower bounds.
    pub lo: Vec<SVector<f64, NX>>,
    /// ν of the upper bounds.
    pub hi: Vec<SVector<f64, NX>>,
    /// The penalty ρ.
    pub rho: f64,
}

impl<const NX: usize> Multipliers<NX> {
    /// Zero multipliers at `points` grid states, with the first penalty.
    pub fn zeros(points: usize) -> Self {
        Self {
            lo: vec![SVector::zeros(); points],
            hi: vec![SVector::zeros(); points],
            rho: RHO_START,
        }
    }

    /// Back to zero, with the first penalty (a cold start).
    pub fn clear(&mut self) {
        self.lo.iter_mut().for_each(|v| *v = SVector::zeros());
        self.hi.iter_mut().for_each(|v| *v = SVector::zeros());
        self.rho = RHO_START;
    }

    /// Copies `other` without allocating (same N).
    pub fn copy_from(&mut self, other: &Self) {
        self.lo.copy_from_slice(&other.lo);
        self.hi.copy_from_slice(&other.hi);
        self.rho = other.rho;
    }

    /// `other`'s multipliers `shift` grid states on, the last held (a warm
    /// start one sampling period on), with the first penalty.
    pub fn shifted_from(&mut self, other: &Self, shift: usize) {
        let last = self.lo.len() - 1;
        for i in 0..=last {
            let j = (i + shift).min(last);
            self.lo[i] = other.lo[j];
            self.hi[i] = other.hi[j];
        }
        self.lo[0] = SVector::zeros();
        self.hi[0] = SVector::zeros();
        self.rho = RHO_START;
    }
}

/// A solution's state bounds: their slopes in the costates, their residual,
/// the multiplier update.
impl<const NX: usize, const NU: usize> Solution<NX, NU> {
    /// φₓ(x_N) with the state bounds' slope at x_N.
    pub(super) fn terminal_grad<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
    ) -> SVector<f64, NX> {
        let n = self.steps();
        self.with_bounds_grad(problem, n, problem.cost.terminal_grad(&self.x[n]))
    }

    /// `l_x` plus the state bounds' slope ψₓ at grid state `i`.
    pub(super) fn with_bounds_grad<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
        i: usize,
        l_x: SVector<f64, NX>,
    ) -> SVector<f64, NX> {
        match problem.penalty(&self.nu, i, &self.x[i]) {
            Some(psi) => l_x + psi.grad,
            None => l_x,
        }
    }

    /// The largest step the multiplier update would make at a grid state,
    /// divided by ρ ([`super::StateBounds::residual`]); zero without
    /// state bounds.
    pub fn bounds_residual<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
    ) -> f64 {
        let Some(sb) = &problem.state_bounds else {
            return 0.0;
        };
        (1..=self.steps())
            .map(|i| sb.residual(&self.x[i], &self.nu.lo[i], &self.nu.hi[i], self.nu.rho))
            .fold(0.0, f64::max)
    }

    /// The largest violation of a state bound at x₁ … x_N (zero without
    /// state bounds).
    pub fn state_violation<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
    ) -> f64 {
        problem.state_bounds.as_ref().map_or(0.0, |sb| {
            self.x[1..]
                .iter()
                .map(|x| sb.violation(x))
                .fold(0.0, f64::max)
        })
    }

    /// The multiplier update at every grid state after x₀.
    pub fn update_multipliers<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &mut self,
        problem: &Problem<D, C, NX, NU>,
    ) {
        if let Some(sb) = &problem.state_bounds {
            let rho = self.nu.rho;
            for i in 1..=self.steps() {
                sb.update(&self.x[i], &mut self.nu.lo[i], &mut self.nu.hi[i], rho);
            }
        }
    }
}
