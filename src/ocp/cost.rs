//! Stage and terminal costs with their derivatives: the [`Cost`] trait the
//! solvers and the sweep use, and the quadratic cost of the paper.

use crate::model::SecondOrder;
use nalgebra::{SMatrix, SVector};

/// ℓ(x, u) on one grid step and φ(x) at the horizon, with exact first and
/// second derivatives (they enter the costates and the Hamiltonian's Hessian).
pub trait Cost<const NX: usize, const NU: usize> {
    /// ℓ(x, u).
    fn stage(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> f64;
    /// (ℓₓ, ℓ_u).
    fn stage_grad(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SVector<f64, NX>, SVector<f64, NU>);
    /// ℓ's second derivatives.
    fn stage_hess(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SecondOrder<NX, NU>;
    /// (ℓₓ, ℓ_u, ℓ's second derivatives) at once, for costs that share work.
    fn stage_derivatives(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SVector<f64, NX>, SVector<f64, NU>, SecondOrder<NX, NU>) {
        let (gx, gu) = self.stage_grad(x, u);
        (gx, gu, self.stage_hess(x, u))
    }
    /// φ(x).
    fn terminal(&self, x: &SVector<f64, NX>) -> f64;
    /// φₓ.
    fn terminal_grad(&self, x: &SVector<f64, NX>) -> SVector<f64, NX>;
    /// φₓₓ.
    fn terminal_hess(&self, x: &SVector<f64, NX>) -> SMatrix<f64, NX, NX>;
    /// Moves the coordinates' origin to the set point's state `x_ref`, for
    /// costs that are not translation invariant (the paper's are: they
    /// ignore it).
    fn retarget(&mut self, _x_ref: &SVector<f64, NX>) {}
}

/// The paper's cost: quadratic stage cost and terminal weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadraticCost<const NX: usize, const NU: usize> {
    /// ℓ.
    pub stage: StageCost<NX, NU>,
    /// φ.
    pub terminal: TerminalCost<NX>,
}

impl<const NX: usize, const NU: usize> Cost<NX, NU> for QuadraticCost<NX, NU> {
    fn stage(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> f64 {
        self.stage.value(x, u)
    }
    fn stage_grad(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SVector<f64, NX>, SVector<f64, NU>) {
        (self.stage.grad_x(x, u), self.stage.grad_u(x, u))
    }
    fn stage_hess(&self, _: &SVector<f64, NX>, _: &SVector<f64, NU>) -> SecondOrder<NX, NU> {
        SecondOrder {
            xx: self.stage.hess_xx(),
            ux: self.stage.hess_ux(),
            uu: self.stage.hess_uu(),
        }
    }
    fn terminal(&self, x: &SVector<f64, NX>) -> f64 {
        self.terminal.value(x)
    }
    fn terminal_grad(&self, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        self.terminal.grad(x)
    }
    fn terminal_hess(&self, _: &SVector<f64, NX>) -> SMatrix<f64, NX, NX> {
        self.terminal.hess()
    }
}

/// ℓ(x, u) = xᵀQ x + 2 xᵀN u + uᵀR u on one grid step.
///
/// The cross term N appears when the continuous cost is integrated exactly
/// over a step with the input held (see [`super::ZeroOrderHold`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageCost<const NX: usize, const NU: usize> {
    /// State weight of the step.
    pub q: SMatrix<f64, NX, NX>,
    /// State-input cross weight of the step.
    pub n: SMatrix<f64, NX, NU>,
    /// Input weight of the step.
    pub r: SMatrix<f64, NU, NU>,
}

impl<const NX: usize, const NU: usize> StageCost<NX, NU> {
    /// The step cost ℓ(x, u).
    pub fn value(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> f64 {
        (x.transpose() * self.q * x + 2.0 * x.transpose() * self.n * u + u.transpose() * self.r * u)
            [(0, 0)]
    }
    /// ∂ℓ/∂x.
    pub fn grad_x(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX> {
        2.0 * (self.q * x + self.n * u)
    }
    /// ∂ℓ/∂u.
    pub fn grad_u(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NU> {
        2.0 * (self.n.transpose() * x + self.r * u)
    }
    /// ∂²ℓ/∂x².
    pub fn hess_xx(&self) -> SMatrix<f64, NX, NX> {
        2.0 * self.q
    }
    /// ∂²ℓ/∂u∂x.
    pub fn hess_ux(&self) -> SMatrix<f64, NU, NX> {
        2.0 * self.n.transpose()
    }
    /// ∂²ℓ/∂u².
    pub fn hess_uu(&self) -> SMatrix<f64, NU, NU> {
        2.0 * self.r
    }
}

/// φ(x) = xᵀP x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerminalCost<const NX: usize> {
    /// The terminal weight P.
    pub p: SMatrix<f64, NX, NX>,
}

impl<const NX: usize> TerminalCost<NX> {
    /// φ(x).
    pub fn value(&self, x: &SVector<f64, NX>) -> f64 {
        (x.transpose() * self.p * x)[(0, 0)]
    }
    /// φₓ.
    pub fn grad(&self, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        2.0 * self.p * x
    }
    /// φₓₓ.
    pub fn hess(&self) -> SMatrix<f64, NX, NX> {
        2.0 * self.p
    }
}
