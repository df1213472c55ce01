//! The first-order optimality (KKT) conditions of the discrete OCP, measured
//! on a solution: what "converged" means.
//!
//! With the costates λ from the adjoint recursion along (x, u), the
//! gradient of J with respect to uᵢ is gᵢ = ∂Hᵢ/∂uᵢ = ℓ_u + F_uᵀλᵢ₊₁. With
//! bounds lo ≤ u ≤ hi and multipliers ν_lo, ν_hi ≥ 0 the conditions are
//! g − ν_lo + ν_hi = 0, ν_lo·(u − lo) = 0, ν_hi·(hi − u) = 0, plus the
//! dynamics x_{i+1} = F(xᵢ, uᵢ). The multipliers are taken from g itself
//! (ν_lo = g⁺ on the lower bound, ν_hi = g⁻ on the upper, zero off both),
//! so each residual is a number a reader can check without the solver's
//! internals. State bounds and path constraints add their own residuals
//! ([`Kkt::state_bounds`], [`Kkt::constraints`]); their multipliers are the
//! penalty's slopes, which enter λ through ℓₓ and g through ℓ_u (see
//! [`super::StateBounds`]).

use super::{Cost, Discretization, InputBounds, Problem, Solution};

/// The KKT residuals of a solution (the largest over the grid, ∞-norms).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kkt {
    /// Stationarity of the Lagrangian: |gᵢⱼ| for an input strictly inside
    /// its bounds; for one on a bound, the part of gᵢⱼ of the wrong sign (a
    /// negative multiplier).
    pub stationarity: f64,
    /// The dynamics defect |x_{i+1} − F(xᵢ, uᵢ)| (single shooting keeps it
    /// at rounding level; a multiple-shooting iterate need not).
    pub defect: f64,
    /// Complementarity: the bound violation. The multipliers are taken so
    /// that ν·(u − lo) = 0 and ν·(hi − u) = 0 hold exactly (zero off a
    /// bound), which leaves what they cannot absorb to the stationarity.
    pub complementarity: f64,
    /// The state bounds' residual: how far the multiplier update would move
    /// them, divided by the penalty ρ (in the states' units: a hard bound's
    /// violation, or the slack of a bound whose multiplier is not yet zero).
    /// Zero without state bounds.
    pub state_bounds: f64,
    /// The same for the path and terminal constraints (in their units).
    pub constraints: f64,
}

impl Kkt {
    /// The largest of the five.
    pub fn max(&self) -> f64 {
        self.subproblem()
            .max(self.state_bounds)
            .max(self.constraints)
    }

    /// The largest but the constraints': the KKT residual of J plus the
    /// constraints' penalty at fixed multipliers, which the Newton
    /// iterations drive to zero between multiplier updates.
    pub fn subproblem(&self) -> f64 {
        self.stationarity.max(self.defect).max(self.complementarity)
    }
}

/// An input within this of a bound is on it.
const ACTIVE_TOL: f64 = 1e-9;

impl<const NX: usize, const NU: usize> Solution<NX, NU> {
    /// The KKT residuals of this solution of `problem`; its costates must be
    /// filled ([`Solution::fill_costates`]).
    pub fn kkt<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
    ) -> Kkt {
        self.kkt_within(problem, problem.bounds.as_ref())
    }

    /// The same with `bounds` in place of the problem's own.
    pub fn kkt_within<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &self,
        problem: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
    ) -> Kkt {
        let mut r = Kkt::default();
        for i in 0..self.steps() {
            let (x, u) = (&self.x[i], &self.u[i]);
            let (_, b) = problem.dynamics.jacobians(x, u);
            let (_, mut l_u) = problem.stage_grad(i, x, u);
            if let Some(p) = self.stage_penalty(problem, i) {
                l_u += p.u;
            }
            let g = l_u + b.transpose() * self.lambda[i + 1];
            r.add_step(problem, bounds, x, u, &self.x[i + 1], &g);
        }
        (r.state_bounds, r.constraints) = self.constraint_residuals(problem);
        r
    }

    /// Fills the costates ([`Solution::fill_costates`]) and measures the KKT
    /// residuals within `bounds` ([`Solution::kkt_within`]) in one backward
    /// pass: one linearization a step where the two take two, which is most
    /// of what a warm solve's convergence test costs.
    pub fn fill_costates_and_kkt<D: Discretization<NX, NU>, C: Cost<NX, NU>>(
        &mut self,
        problem: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
    ) -> Kkt {
        let n = self.steps();
        let mut r = Kkt::default();
        self.lambda[n] = self.terminal_grad(problem);
        for i in (0..n).rev() {
            let (x, u) = (&self.x[i], &self.u[i]);
            let (a, b) = problem.dynamics.jacobians(x, u);
            let (mut l_x, mut l_u) = problem.stage_grad(i, x, u);
            if let Some(p) = self.stage_penalty(problem, i) {
                (l_x, l_u) = (l_x + p.x, l_u + p.u);
            }
            let g = l_u + b.transpose() * self.lambda[i + 1];
            r.add_step(problem, bounds, x, u, &self.x[i + 1], &g);
            self.lambda[i] = l_x + a.transpose() * self.lambda[i + 1];
        }
        (r.state_bounds, r.constraints) = self.constraint_residuals(problem);
        r
    }
}

impl Kkt {
    /// Takes in the residuals of one grid step: its dynamics defect, and for
    /// each input its gradient `g` = ∂H/∂u against its bounds.
    fn add_step<D: Discretization<NX, NU>, C: Cost<NX, NU>, const NX: usize, const NU: usize>(
        &mut self,
        problem: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
        x: &nalgebra::SVector<f64, NX>,
        u: &nalgebra::SVector<f64, NU>,
        x_next: &nalgebra::SVector<f64, NX>,
        g: &nalgebra::SVector<f64, NU>,
    ) {
        let next = problem.dynamics.transition(x, u);
        self.defect = self.defect.max((x_next - next).amax());
        for j in 0..NU {
            let (gj, uj) = (g[j], u[j]);
            let (lo, hi) = bounds.map_or((f64::NEG_INFINITY, f64::INFINITY), |bd| {
                (bd.lo[j], bd.hi[j])
            });
            let tol = ACTIVE_TOL * (1.0 + uj.abs());
            // On a bound the multiplier is the gradient's part that pushes
            // into it (the rest is the residual); off both, it is zero, and
            // the whole gradient is the residual.
            let stationarity = if uj <= lo + tol {
                (-gj).max(0.0)
            } else if uj >= hi - tol {
                gj.max(0.0)
            } else {
                gj.abs()
            };
            let violation = (lo - uj).max(uj - hi).max(0.0);
            self.stationarity = self.stationarity.max(stationarity);
            self.complementarity = self.complementarity.max(violation);
        }
    }
}
