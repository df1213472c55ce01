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

use super::{Cost, Discretization, Problem, Solution, SolveError, box_qp};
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

/// Tolerance for an input to count as on its bound.
const ACTIVE_TOL: f64 = 1e-9;

/// Runs the backward sweep along `sol`, writing into `gains`.
///
/// With input bounds, inputs on a bound form the active set: their gain rows
/// are zero (they stay clamped under small perturbations, as in box-DDP) and
/// the free inputs' gains come from the reduced Quu. Fails when (reduced) Quu
/// is not positive definite: then the solution is no strict minimum and no
/// neighbouring extremal exists.
pub fn sweep<D, C, const NX: usize, const NU: usize>(
    problem: &Problem<D, C, NX, NU>,
    sol: &Solution<NX, NU>,
    gains: &mut Gains<NX, NU>,
) -> Result<(), SolveError>
where
    D: Discretization<NX, NU>,
    C: Cost<NX, NU>,
{
    let n = sol.steps();
    let mut s = problem.terminal_hess(&sol.x[n]);
    if let Some(psi) = sol.stage_penalty(problem, n) {
        s += psi.xx;
    }
    gains.s[n] = s;
    for i in (0..n).rev() {
        let (x, u) = (&sol.x[i], &sol.u[i]);
        let (a, b, curvature) = problem.dynamics.derivatives(x, u, &sol.lambda[i + 1]);
        let stage = problem.stage_hess(i, x, u);
        let mut h_xx = stage.xx + curvature.xx;
        let mut h_ux = stage.ux + curvature.ux;
        let mut h_uu = stage.uu + curvature.uu;
        // A constraint near or past activity: ψ's curvature ρ∇g∇gᵀ, so the
        // gain holds it against δx (a stiff spring, to first order).
        if let Some(psi) = sol.stage_penalty(problem, i) {
            h_xx += psi.xx;
            h_ux += psi.ux;
            h_uu += psi.uu;
        }
        // S·A and S·B once, and transposed products without materializing
        // the transposes: the textbook form is the oracle in the tests below.
        let (sa, sb) = (s * a, s * b);
        let q_xx = h_xx + a.tr_mul(&sa);
        let mut q_uu = h_uu + b.tr_mul(&sb);
        let mut q_ux = h_ux + b.tr_mul(&sa);
        if let Some(bounds) = &problem.bounds {
            // Active inputs: identity rows/columns in Quu, zero rows in Qux,
            // so that K's rows for them vanish and the free block is exact.
            let free = bounds.active(u, ACTIVE_TOL).map(|active| !active);
            q_uu = box_qp::masked(&q_uu, &free);
            for (j, free) in free.into_iter().enumerate() {
                if !free {
                    q_ux.row_mut(j).fill(0.0);
                }
            }
        }
        // Positive definiteness is checked by a Cholesky factorization off the
        // critical path; K comes from nalgebra's closed-form small inverse, so
        // the serial chain S_{i+1} → S_i holds one division instead of many.
        if q_uu.cholesky().is_none() {
            return Err(SolveError::NotPositiveDefinite { step: i });
        }
        let inv = q_uu
            .try_inverse()
            .ok_or(SolveError::NotPositiveDefinite { step: i })?;
        let k = inv * q_ux;
        let s_i = q_xx - q_ux.tr_mul(&k);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{SecondOrder, Unicycle, UnicycleParams};
    use crate::ocp::{QuadraticCost, StageCost, TerminalCost};
    use nalgebra::{SMatrix, SVector};

    /// A discretization with curvature (Euler step of the unicycle), so that
    /// every term of the sweep is exercised.
    struct Euler(Unicycle, f64);
    impl Discretization<5, 2> for Euler {
        fn dt(&self) -> f64 {
            self.1
        }
        fn transition(&self, x: &SVector<f64, 5>, u: &SVector<f64, 2>) -> SVector<f64, 5> {
            use crate::model::Model;
            x + self.0.f(x, u) * self.1
        }
        fn jacobians(
            &self,
            x: &SVector<f64, 5>,
            u: &SVector<f64, 2>,
        ) -> (SMatrix<f64, 5, 5>, SMatrix<f64, 5, 2>) {
            use crate::model::Model;
            (
                SMatrix::identity() + self.0.f_x(x, u) * self.1,
                self.0.f_u(x, u) * self.1,
            )
        }
        fn weighted_hessian(
            &self,
            x: &SVector<f64, 5>,
            u: &SVector<f64, 2>,
            l: &SVector<f64, 5>,
        ) -> SecondOrder<5, 2> {
            use crate::model::Model;
            let h = self.0.weighted_hessian(x, u, l);
            SecondOrder {
                xx: h.xx * self.1,
                ux: h.ux * self.1,
                uu: h.uu * self.1,
            }
        }
    }

    /// The sweep written exactly as the formulas read.
    fn textbook(
        p: &Problem<Euler, QuadraticCost<5, 2>, 5, 2>,
        sol: &Solution<5, 2>,
    ) -> Vec<SMatrix<f64, 2, 5>> {
        let mut s = p.cost.terminal.hess();
        let mut ks = vec![SMatrix::zeros(); sol.steps()];
        for i in (0..sol.steps()).rev() {
            let (a, b) = p.dynamics.jacobians(&sol.x[i], &sol.u[i]);
            let c = p
                .dynamics
                .weighted_hessian(&sol.x[i], &sol.u[i], &sol.lambda[i + 1]);
            let q_xx = p.cost.stage.hess_xx() + c.xx + a.transpose() * s * a;
            let q_uu = p.cost.stage.hess_uu() + c.uu + b.transpose() * s * b;
            let q_ux = p.cost.stage.hess_ux() + c.ux + b.transpose() * s * a;
            let k = q_uu.try_inverse().unwrap() * q_ux;
            s = q_xx - q_ux.transpose() * k;
            ks[i] = k;
        }
        ks
    }

    #[test]
    fn optimized_sweep_matches_the_textbook_formulas() {
        let robot = Unicycle {
            params: UnicycleParams {
                mass: 2.0,
                inertia: 0.3,
                la: 0.4,
            },
        };
        let stage = StageCost {
            q: SMatrix::identity() * 0.1,
            n: SMatrix::zeros(),
            r: SMatrix::identity() * 0.05,
        };
        let terminal = TerminalCost {
            p: SMatrix::identity(),
        };
        let p = Problem::new(Euler(robot, 0.05), QuadraticCost { stage, terminal }, 40);
        let mut sol = Solution::zeros(40, 0.05);
        sol.x[0] = SVector::from([1.0, -0.5, 0.3, 0.8, 0.2]);
        for (i, u) in sol.u.iter_mut().enumerate() {
            *u = SVector::from([(i as f64 * 0.1).sin(), 0.3 - 0.01 * i as f64]);
        }
        sol.roll_out(&p);
        sol.fill_costates(&p);
        let mut gains = Gains::zeros(40);
        sweep(&p, &sol, &mut gains).unwrap();
        for (ours, want) in gains.k.iter().zip(textbook(&p, &sol)) {
            assert!(
                (ours - want).amax() <= 1e-10 * (1.0 + want.amax()),
                "{ours} vs {want}"
            );
        }
    }
}
