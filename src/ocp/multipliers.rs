//! The multipliers of the state bounds and of the path constraints, a
//! solution's duals beside its costates, and what a solution does with them:
//! their slopes in the costates, their residual, their update (see
//! [`super::StateBounds`] for the method).

use super::path_constraints::{MAX_CONSTRAINTS, StagePenalty};
use super::state_bounds::RHO_START;
use super::{Cost, Discretization, Problem, Solution};
use nalgebra::SVector;

/// The bounds' multipliers ν_lo, ν_hi ≥ 0 at the grid states x₀ … x_N (those
/// at x₀ stay zero), the path constraints' at stages 0 … N−1 and the
/// terminal constraints' at N, and the penalty ρ they go with: the dual
/// variables of a solution besides its costates.
#[derive(Clone, Debug, PartialEq)]
pub struct Multipliers<const NX: usize> {
    /// ν of the lower bounds.
    pub lo: Vec<SVector<f64, NX>>,
    /// ν of the upper bounds.
    pub hi: Vec<SVector<f64, NX>>,
    /// ν of the path constraints (the terminal ones' at N).
    pub path: Vec<[f64; MAX_CONSTRAINTS]>,
    /// The penalty ρ.
    pub rho: f64,
}

impl<const NX: usize> Multipliers<NX> {
    /// Zero multipliers at `points` grid states, with the first penalty.
    pub fn zeros(points: usize) -> Self {
        Self {
            lo: vec![SVector::zeros(); points],
            hi: vec![SVector::zeros(); points],
            path: vec![[0.0; MAX_CONSTRAINTS]; points],
            rho: RHO_START,
        }
    }

    /// Back to zero, with the first penalty (a cold start).
    pub fn clear(&mut self) {
        self.lo.iter_mut().for_each(|v| *v = SVector::zeros());
        self.hi.iter_mut().for_each(|v| *v = SVector::zeros());
        self.path
            .iter_mut()
            .for_each(|v| *v = [0.0; MAX_CONSTRAINTS]);
        self.rho = RHO_START;
    }

    /// Copies `other` without allocating (same N).
    pub fn copy_from(&mut self, other: &Self) {
        self.lo.copy_from_slice(&other.lo);
        self.hi.copy_from_slice(&other.hi);
        self.path.copy_from_slice(&other.path);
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
            self.path[i] = other.path[j];
        }
        // The terminal constraints' stay the last state's.
        self.path[last] = other.path[last];
        self.lo[0] = SVector::zeros();
        self.hi[0] = SVector::zeros();
        self.rho = RHO_START;
    }
}

/// A solution's constraints (state bounds and path constraints): their
/// slopes in the costates, their residual, the multiplier update.
impl<const NX: usize, const NU: usize> Solution<NX, NU> {
    /// The penalty of every constraint at grid stage `i` (its state, and its
    /// input before the last), when the problem has any there.
    pub(super) fn stage_penalty<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
        i: usize,
    ) -> Option<StagePenalty<NX, NU>> {
        problem.penalty(&self.nu, i, &self.x[i], self.u.get(i))
    }

    /// φₓ(x_N) with the constraints' slope at x_N.
    pub(super) fn terminal_grad<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
    ) -> SVector<f64, NX> {
        let n = self.steps();
        let phi_x = problem.terminal_grad(&self.x[n]);
        self.stage_penalty(problem, n)
            .map_or(phi_x, |p| phi_x + p.x)
    }

    /// The largest step the multiplier update would make at a grid state,
    /// divided by ρ, for the state bounds ([`super::StateBounds::residual`])
    /// and for the path constraints: zero where there are none.
    pub fn constraint_residuals<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
    ) -> (f64, f64) {
        let n = self.steps();
        let bounds = problem.state_bounds.as_ref().map_or(0.0, |sb| {
            (1..=n)
                .map(|i| sb.residual(&self.x[i], &self.nu.lo[i], &self.nu.hi[i], self.nu.rho))
                .fold(0.0, f64::max)
        });
        let path = problem.constraints.as_ref().map_or(0.0, |pc| {
            (0..=n)
                .map(|i| {
                    let mut nu = self.nu.path[i];
                    pc.update(i, n, &self.x[i], self.u.get(i), &mut nu, self.nu.rho)
                })
                .fold(0.0, f64::max)
        });
        (bounds, path)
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

    /// The largest violation max(0, g) of a path or terminal constraint
    /// (zero without them).
    pub fn constraint_violation<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
    ) -> f64 {
        let n = self.steps();
        problem.constraints.as_ref().map_or(0.0, |pc| {
            (0..=n)
                .map(|i| pc.violation(i, n, &self.x[i], self.u.get(i)))
                .fold(0.0, f64::max)
        })
    }

    /// The multiplier update at every grid stage.
    pub fn update_multipliers<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &mut self,
        problem: &Problem<D, C, NX, NU>,
    ) {
        let (n, rho) = (self.steps(), self.nu.rho);
        if let Some(sb) = &problem.state_bounds {
            for i in 1..=n {
                sb.update(&self.x[i], &mut self.nu.lo[i], &mut self.nu.hi[i], rho);
            }
        }
        if let Some(pc) = &problem.constraints {
            for i in 0..=n {
                pc.update(i, n, &self.x[i], self.u.get(i), &mut self.nu.path[i], rho);
            }
        }
    }
}
