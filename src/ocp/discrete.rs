//! Discrete-time dynamics x_{i+1} = F(xᵢ, uᵢ) on the OCP grid.

use super::StageCost;
use crate::model::{LinearModel, SecondOrder};
use nalgebra::{DMatrix, SMatrix, SVector};

/// One grid step of the dynamics with the input held, and the derivatives the
/// sweep needs: the discrete Hamiltonian is Hᵢ = ℓ(xᵢ, uᵢ) + λᵢ₊₁ᵀF(xᵢ, uᵢ).
pub trait Discretization<const NX: usize, const NU: usize> {
    /// The grid step Δ in seconds.
    fn dt(&self) -> f64;
    /// F(x, u).
    fn transition(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX>;
    /// (Fₓ, F_u) at (x, u).
    fn jacobians(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>);
    /// Σⱼ λⱼ ∇²Fⱼ(x, u).
    fn weighted_hessian(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        lambda: &SVector<f64, NX>,
    ) -> SecondOrder<NX, NU>;
    /// (Fₓ, F_u, Σⱼ λⱼ ∇²Fⱼ) at once, for discretizations that share work
    /// between them (RK4's stages).
    fn derivatives(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        lambda: &SVector<f64, NX>,
    ) -> (
        SMatrix<f64, NX, NX>,
        SMatrix<f64, NX, NU>,
        SecondOrder<NX, NU>,
    ) {
        let (a, b) = self.jacobians(x, u);
        (a, b, self.weighted_hessian(x, u, lambda))
    }
    /// Moves the coordinates' origin to the set point's state `x_ref`, for
    /// dynamics that are not translation invariant (the paper's are: they
    /// ignore it).
    fn retarget(&mut self, _x_ref: &SVector<f64, NX>) {}
}

/// A discretization whose F is affine in (x, u): its Jacobians are the same
/// everywhere and its second derivatives vanish, so a Riccati recursion solves
/// the OCP exactly.
pub trait LinearDiscretization<const NX: usize, const NU: usize>: Discretization<NX, NU> {}

/// Exact zero-order-hold discretization of a linear model, together with the
/// exact integral of the quadratic cost over one step (Van Loan's method).
#[derive(Clone, Copy, Debug)]
pub struct ZeroOrderHold<const NX: usize, const NU: usize> {
    /// e^{AΔ}.
    pub a: SMatrix<f64, NX, NX>,
    /// ∫₀^Δ e^{Aτ} dτ B.
    pub b: SMatrix<f64, NX, NU>,
    /// ∫₀^Δ (xᵀQx + uᵀRu) dτ as a function of (x(0), u).
    pub cost: StageCost<NX, NU>,
    dt: f64,
}

impl<const NX: usize, const NU: usize> ZeroOrderHold<NX, NU> {
    /// Discretizes `model` with step `dt`, weighting the cost with `q` and `r`.
    pub fn new<M: LinearModel<NX, NU>>(
        model: &M,
        q: &SMatrix<f64, NX, NX>,
        r: &SMatrix<f64, NU, NU>,
        dt: f64,
    ) -> Self {
        let nz = NX + NU;
        // M = [[A, B], [0, 0]] generates (x, u) with u held.
        let mut m = DMatrix::<f64>::zeros(nz, nz);
        m.view_mut((0, 0), (NX, NX)).copy_from(&model.a());
        m.view_mut((0, NX), (NX, NU)).copy_from(&model.b());
        let mut w = DMatrix::<f64>::zeros(nz, nz);
        w.view_mut((0, 0), (NX, NX)).copy_from(q);
        w.view_mut((NX, NX), (NU, NU)).copy_from(r);
        // Van Loan: exp([[-Mᵀ, W], [0, M]]Δ) = [[·, F12], [0, e^{MΔ}]], and
        // ∫₀^Δ e^{Mᵀτ} W e^{Mτ} dτ = e^{MΔ}ᵀ F12.
        let mut c = DMatrix::<f64>::zeros(2 * nz, 2 * nz);
        c.view_mut((0, 0), (nz, nz)).copy_from(&(-m.transpose()));
        c.view_mut((0, nz), (nz, nz)).copy_from(&w);
        c.view_mut((nz, nz), (nz, nz)).copy_from(&m);
        let e = (c * dt).exp();
        let phi = e.view((nz, nz), (nz, nz)).clone_owned();
        let f12 = e.view((0, nz), (nz, nz)).clone_owned();
        let omega = phi.transpose() * f12;
        let omega = (&omega + omega.transpose()) * 0.5;
        Self {
            a: phi.fixed_view::<NX, NX>(0, 0).into_owned(),
            b: phi.fixed_view::<NX, NU>(0, NX).into_owned(),
            cost: StageCost {
                q: omega.fixed_view::<NX, NX>(0, 0).into_owned(),
                n: omega.fixed_view::<NX, NU>(0, NX).into_owned(),
                r: omega.fixed_view::<NU, NU>(NX, NX).into_owned(),
            },
            dt,
        }
    }
}

impl<const NX: usize, const NU: usize> Discretization<NX, NU> for ZeroOrderHold<NX, NU> {
    fn dt(&self) -> f64 {
        self.dt
    }
    fn transition(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX> {
        self.a * x + self.b * u
    }
    fn jacobians(
        &self,
        _: &SVector<f64, NX>,
        _: &SVector<f64, NU>,
    ) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
        (self.a, self.b)
    }
    fn weighted_hessian(
        &self,
        _: &SVector<f64, NX>,
        _: &SVector<f64, NU>,
        _: &SVector<f64, NX>,
    ) -> SecondOrder<NX, NU> {
        SecondOrder::zeros()
    }
}

impl<const NX: usize, const NU: usize> LinearDiscretization<NX, NU> for ZeroOrderHold<NX, NU> {}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DoubleIntegrator;

    #[test]
    fn double_integrator_zoh_matches_closed_form_and_quadrature() {
        let dt = 0.05;
        let q = SMatrix::<f64, 4, 4>::from_diagonal(&SVector::from([1.0, 2.0, 3.0, 4.0]));
        let r = SMatrix::<f64, 2, 2>::from_diagonal(&SVector::from([0.5, 1.5]));
        let z = ZeroOrderHold::new(&DoubleIntegrator, &q, &r, dt);
        // Closed form: per axis [[1, Δ], [0, 1]] and [Δ²/2, Δ].
        assert!((z.a[(0, 1)] - dt).abs() < 1e-15 && (z.a[(0, 0)] - 1.0).abs() < 1e-15);
        assert!((z.b[(0, 0)] - dt * dt / 2.0).abs() < 1e-15 && (z.b[(1, 0)] - dt).abs() < 1e-15);
        // The step cost against a fine midpoint quadrature of the continuous
        // cost along the exact trajectory from (x0, u).
        let x0 = SVector::from([1.0, -2.0, 0.5, 3.0]);
        let u = SVector::from([4.0, -1.0]);
        let n = 20_000;
        let h = dt / n as f64;
        let mut integral = 0.0;
        for k in 0..n {
            let t = (k as f64 + 0.5) * h;
            let x = SVector::from([
                x0[0] + x0[1] * t + u[0] * t * t / 2.0,
                x0[1] + u[0] * t,
                x0[2] + x0[3] * t + u[1] * t * t / 2.0,
                x0[3] + u[1] * t,
            ]);
            integral += h * ((x.transpose() * q * x)[(0, 0)] + (u.transpose() * r * u)[(0, 0)]);
        }
        let exact = z.cost.value(&x0, &u);
        assert!(
            (exact - integral).abs() < 1e-9 * integral,
            "{exact} vs {integral}"
        );
    }
}
