//! One RK4 step of a nonlinear model as the OCP's discrete dynamics, with
//! exact first and second derivatives.
//!
//! F(x, u) = x + Δ/6 (k₁ + 2k₂ + 2k₃ + k₄), kᵢ = f(yᵢ, u), y₁ = x,
//! y₂ = x + Δ/2 k₁, y₃ = x + Δ/2 k₂, y₄ = x + Δ k₃. Jacobians follow the stages
//! forward. Every operation but f is linear, so the Hessian of λᵀF is the sum
//! over the stages of the stage Hessians ∇²(μᵢᵀf) weighted by the adjoints
//! μᵢ = ∂(λᵀF)/∂kᵢ and pulled back by the stage Jacobians ∂(yᵢ, u)/∂(x, u):
//! exact, with no finite differences.

use super::Discretization;
use crate::model::{Model, SecondOrder, rk4_step};
use nalgebra::{SMatrix, SVector};

/// RK4 discretization of a model.
#[derive(Clone, Copy, Debug)]
pub struct Rk4<M> {
    /// The continuous-time model.
    pub model: M,
    dt: f64,
}

impl<M> Rk4<M> {
    /// One RK4 step of `dt` seconds of `model`.
    pub fn new(model: M, dt: f64) -> Self {
        Self { model, dt }
    }
}

/// The stages of one step and their sensitivities to (x, u).
struct Stages<const NX: usize, const NU: usize> {
    y: [SVector<f64, NX>; 4],
    /// ∂yᵢ/∂x and ∂yᵢ/∂u.
    dy: [(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>); 4],
    /// ∂kᵢ/∂x and ∂kᵢ/∂u.
    dk: [(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>); 4],
    /// f_y at each stage.
    fy: [SMatrix<f64, NX, NX>; 4],
}

impl<M> Rk4<M> {
    // Stage i reads stage i − 1 of several arrays: an index is clearer here.
    #[allow(clippy::needless_range_loop)]
    fn stages<const NX: usize, const NU: usize>(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> Stages<NX, NU>
    where
        M: Model<NX, NU>,
    {
        let h = self.dt;
        let c = [0.0, h / 2.0, h / 2.0, h];
        let eye = SMatrix::<f64, NX, NX>::identity();
        let mut st = Stages {
            y: [*x; 4],
            dy: [(eye, SMatrix::zeros()); 4],
            dk: [(SMatrix::zeros(), SMatrix::zeros()); 4],
            fy: [SMatrix::zeros(); 4],
        };
        let mut k_prev = SVector::<f64, NX>::zeros();
        for i in 0..4 {
            if i > 0 {
                st.y[i] = x + k_prev * c[i];
                st.dy[i] = (eye + st.dk[i - 1].0 * c[i], st.dk[i - 1].1 * c[i]);
            }
            let (k, fy, fu) = self.model.f_and_jacobians(&st.y[i], u);
            st.fy[i] = fy;
            st.dk[i] = (fy * st.dy[i].0, fy * st.dy[i].1 + fu);
            k_prev = k;
        }
        st
    }
}

/// RK4's stage weights.
const WEIGHTS: [f64; 4] = [1.0, 2.0, 2.0, 1.0];

impl<const NX: usize, const NU: usize> Stages<NX, NU> {
    /// Fₓ = I + Δ/6 Σ wᵢ ∂kᵢ/∂x and F_u = Δ/6 Σ wᵢ ∂kᵢ/∂u.
    fn jacobians(&self, dt: f64) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
        let mut a = SMatrix::<f64, NX, NX>::identity();
        let mut b = SMatrix::<f64, NX, NU>::zeros();
        for (w, (kx, ku)) in WEIGHTS.iter().zip(&self.dk) {
            a += kx * (dt / 6.0 * w);
            b += ku * (dt / 6.0 * w);
        }
        (a, b)
    }
}

impl<M: Model<NX, NU>, const NX: usize, const NU: usize> Discretization<NX, NU> for Rk4<M> {
    fn dt(&self) -> f64 {
        self.dt
    }
    fn transition(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX> {
        rk4_step(|_, y| self.model.f(y, u), 0.0, x, self.dt)
    }
    fn jacobians(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
        self.stages(x, u).jacobians(self.dt)
    }
    fn weighted_hessian(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        lambda: &SVector<f64, NX>,
    ) -> SecondOrder<NX, NU> {
        self.derivatives(x, u, lambda).2
    }
    fn retarget(&mut self, x_ref: &SVector<f64, NX>) {
        self.model.set_origin(x_ref);
    }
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
        let h = self.dt;
        let st = self.stages(x, u);
        let (a, b) = st.jacobians(h);
        // Adjoints of the stages, last to first.
        let mut mu = [SVector::<f64, NX>::zeros(); 4];
        mu[3] = lambda * (h / 6.0);
        mu[2] = lambda * (h / 3.0) + st.fy[3].tr_mul(&mu[3]) * h;
        mu[1] = lambda * (h / 3.0) + st.fy[2].tr_mul(&mu[2]) * (h / 2.0);
        mu[0] = lambda * (h / 6.0) + st.fy[1].tr_mul(&mu[1]) * (h / 2.0);
        let mut out = SecondOrder::zeros();
        for ((y, mu), (yx, yu)) in st.y.iter().zip(&mu).zip(&st.dy) {
            let w = self.model.weighted_hessian(y, u, mu);
            // Jᵀ W J with J = [[Yx, Yu], [0, I]].
            let wyy_yx = w.xx * yx;
            let wyy_yu = w.xx * yu;
            out.xx += yx.tr_mul(&wyy_yx);
            out.ux += yu.tr_mul(&wyy_yx) + w.ux * yx;
            out.uu += yu.tr_mul(&wyy_yu) + yu.tr_mul(&w.ux.transpose()) + w.ux * yu + w.uu;
        }
        out.xx = (out.xx + out.xx.transpose()) * 0.5;
        out.uu = (out.uu + out.uu.transpose()) * 0.5;
        (a, b, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_support::{assert_central_differences, point, robot};
    use crate::model::{DoubleIntegrator, Unicycle};
    use crate::ocp::ZeroOrderHold;

    /// One RK4 step of 50 ms of the test unicycle.
    fn step() -> Rk4<Unicycle> {
        Rk4::new(robot(), 0.05)
    }

    #[test]
    fn jacobians_match_central_differences_of_the_step() {
        let d = step();
        let (x, u, _) = point();
        let (a, b) = d.jacobians(&x, &u);
        let e = 1e-6;
        assert_central_differences(|x| d.transition(x, &u), &x, &a, e, 1e-8, "A");
        assert_central_differences(|u| d.transition(&x, u), &u, &b, e, 1e-8, "B");
    }

    #[test]
    fn weighted_hessian_matches_differences_of_the_jacobians() {
        let d = step();
        let (x, u, lam) = point();
        let h = d.weighted_hessian(&x, &u, &lam);
        let e = 1e-5;
        // ∇ₓ(λᵀF) = Aᵀλ and ∇ᵤ(λᵀF) = Bᵀλ, differenced in x and in u.
        let grad = |x: &SVector<f64, 5>, u: &SVector<f64, 2>| {
            let (a, b) = d.jacobians(x, u);
            (a.tr_mul(&lam), b.tr_mul(&lam))
        };
        assert_central_differences(|x| grad(x, &u).0, &x, &h.xx, e, 1e-7, "xx");
        assert_central_differences(|x| grad(x, &u).1, &x, &h.ux, e, 1e-7, "ux");
        assert_central_differences(|u| grad(&x, u).1, &u, &h.uu, e, 1e-7, "uu");
        assert!(
            h.xx.amax() > 1e-3 && h.ux.amax() > 1e-4,
            "the test sees curvature"
        );
    }

    #[test]
    fn rk4_of_the_double_integrator_is_its_exact_discretization() {
        // RK4 is exact for ẋ = Ax + Bu with A² = 0 and u held.
        let (q, r) = (SMatrix::identity(), SMatrix::identity());
        let zoh = ZeroOrderHold::new(&DoubleIntegrator, &q, &r, 0.05);
        let rk4 = Rk4::new(DoubleIntegrator, 0.05);
        let (x, u) = (
            SVector::from([1.0, -2.0, 0.5, 3.0]),
            SVector::from([0.3, -0.7]),
        );
        let (a, b) = rk4.jacobians(&x, &u);
        assert!((a - zoh.a).amax() < 1e-15 && (b - zoh.b).amax() < 1e-15);
        assert!((rk4.transition(&x, &u) - zoh.transition(&x, &u)).amax() < 1e-14);
        assert_eq!(rk4.weighted_hessian(&x, &u, &x), SecondOrder::zeros());
    }
}
