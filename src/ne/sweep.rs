//! The NE backward sweep: the discrete counterpart of the paper's eqs. 11-13.
//!
//! Along x*, u*, λ*, with Hᵢ = ℓ(xᵢ, uᵢ) + λᵢ₊₁ᵀF(xᵢ, uᵢ), S_N = φₓₓ and
//!
//! ```text
//! Qxx = Hxx + AᵢᵀSᵢ₊₁Aᵢ,  Quu = Huu + BᵢᵀSᵢ₊₁Bᵢ,  Qux = Hux + BᵢᵀSᵢ₊₁Aᵢ
//! Kᵢ = Quu⁻¹Qux,          Sᵢ = Qxx − QuxᵀKᵢ
//! ```
//!
//! This is DDP's backward pass at a converged solution (S = Vₓₓ). The
//! Hamiltonian's second derivatives include the λ-weighted curvature of F, so
//! the same code is exact for linear models and first-order for nonlinear ones.

use crate::ocp::{Discretization, Problem, Solution, SolveError};
use nalgebra::SMatrix;

/// The sweep's output along one solution.
#[derive(Clone, Debug, PartialEq)]
pub struct Gains<const NX: usize, const NU: usize> {
    /// NE gains K₀ … K_{N−1}: δuᵢ = −Kᵢ δxᵢ.
    pub k: Vec<SMatrix<f64, NU, NX>>,
    /// Aᵢ = Fₓ(x*ᵢ, u*ᵢ), for propagating δx.
    pub a: Vec<SMatrix<f64, NX, NX>>,
    /// Bᵢ = F_u(x*ᵢ, u*ᵢ).
    pub b: Vec<SMatrix<f64, NX, NU>>,
    /// The Riccati matrices S₀ … S_N (the Hessian of the optimal cost-to-go).
    pub s: Vec<SMatrix<f64, NX, NX>>,
}

impl<const NX: usize, const NU: usize> Gains<NX, NU> {
    /// Zero gains with room for `steps` grid steps.
    pub fn zeros(steps: usize) -> Self {
        Self {
            k: vec![SMatrix::zeros(); steps],
            a: vec![SMatrix::zeros(); steps],
            b: vec![SMatrix::zeros(); steps],
            s: vec![SMatrix::zeros(); steps + 1],
        }
    }

    /// True when every gain is finite.
    pub fn is_finite(&self) -> bool {
        self.k.iter().all(|m| m.iter().all(|c| c.is_finite()))
    }

    /// Copies `other` into `self` without allocating (same N).
    pub fn copy_from(&mut self, other: &Self) {
        self.k.copy_from_slice(&other.k);
        self.a.copy_from_slice(&other.a);
        self.b.copy_from_slice(&other.b);
        self.s.copy_from_slice(&other.s);
    }
}

/// Runs the backward sweep along `sol`, writing into `gains`.
///
/// Fails when Quu is not positive definite: then the solution is no strict
/// minimum and no neighbouring extremal exists.
pub fn sweep<D: Discretization<NX, NU>, const NX: usize, const NU: usize>(
    problem: &Problem<D, NX, NU>,
    sol: &Solution<NX, NU>,
    gains: &mut Gains<NX, NU>,
) -> Result<(), SolveError> {
    let n = sol.steps();
    let stage = &problem.stage;
    let mut s = problem.terminal.hess();
    gains.s[n] = s;
    for i in (0..n).rev() {
        let (x, u) = (&sol.x[i], &sol.u[i]);
        let (a, b) = problem.dynamics.jacobians(x, u);
        let curvature = problem.dynamics.weighted_hessian(x, u, &sol.lambda[i + 1]);
        let h_xx = stage.hess_xx() + curvature.xx;
        let h_ux = stage.hess_ux() + curvature.ux;
        let h_uu = stage.hess_uu() + curvature.uu;
        let q_xx = h_xx + a.transpose() * s * a;
        let q_uu = h_uu + b.transpose() * s * b;
        let q_ux = h_ux + b.transpose() * s * a;
        let chol = q_uu
            .cholesky()
            .ok_or(SolveError::NotPositiveDefinite { step: i })?;
        let k = chol.solve(&q_ux);
        let s_i = q_xx - q_ux.transpose() * k;
        s = (s_i + s_i.transpose()) * 0.5;
        gains.k[i] = k;
        gains.a[i] = a;
        gains.b[i] = b;
        gains.s[i] = s;
    }
    if gains.is_finite() {
        Ok(())
    } else {
        Err(SolveError::NotFinite)
    }
}
