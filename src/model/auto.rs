//! Exact derivatives of a [`ModelSpec`] by forward-mode automatic
//! differentiation (`num_dual`), and the [`Model`] the solver uses.
//!
//! f is evaluated in dual numbers whose derivative parts are static vectors:
//! first-order duals seeded on x (then on u) give ∂f/∂x and ∂f/∂u; for the
//! Hamiltonian's Hessian, the scalar λᵀf is evaluated in second-order duals
//! on x, on u, and in hyper-duals on (x, u) for the mixed block. Everything
//! stays on the stack, and no step size enters: the results are exact to
//! round-off, as hand-written derivatives are.

use super::spec::{ModelSpec, Scalar};
use super::{Model, SecondOrder};
use nalgebra::{Const, SMatrix, SVector, Vector4};
use num_dual::{Derivative, Dual2Vec, DualVec, HyperDualVec};

/// A [`ModelSpec`] as the solver's [`Model`], its derivatives automatic.
///
/// `origin` shifts the state: f̃(x̃, u) = f(x̃ + origin, u). The controller
/// plans in coordinates relative to the set point's equilibrium (so that its
/// warm starts and tail law are the same wherever the set point is); the
/// plant and the prediction use origin 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Auto<M, const NX: usize, const NY: usize> {
    /// The model.
    pub spec: M,
    /// The state the coordinates are relative to.
    pub origin: SVector<f64, NX>,
}

impl<M, const NX: usize, const NY: usize> Auto<M, NX, NY> {
    /// `spec` in absolute coordinates.
    pub fn new(spec: M) -> Self {
        Self {
            spec,
            origin: SVector::zeros(),
        }
    }
}

/// `x` lifted into duals with no derivative part: a constant.
fn constant<S: Scalar, const N: usize>(x: &SVector<f64, N>) -> SVector<S, N> {
    x.map(S::from)
}

/// (f, ∂f/∂x, ∂f/∂u) of `spec` at (x, u).
pub fn jacobians<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>(
    spec: &M,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> (SVector<f64, NX>, SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    let (f, fx) = seeded_jacobian(|x| spec.f(&x, &constant(u)), x);
    let (_, fu) = seeded_jacobian(|u| spec.f(&constant(x), &u), u);
    (f, fx, fu)
}

/// (g(v), ∂g/∂v) of a vector function of one static vector.
pub fn seeded_jacobian<const N: usize, const R: usize>(
    g: impl FnOnce(SVector<DualVec<f64, Const<N>>, N>) -> SVector<DualVec<f64, Const<N>>, R>,
    v: &SVector<f64, N>,
) -> (SVector<f64, R>, SMatrix<f64, R, N>) {
    let mut d = v.map(DualVec::from_re);
    for (i, di) in d.iter_mut().enumerate() {
        di.eps = Derivative::derivative_generic(Const::<N>, Const::<1>, i);
    }
    let out = g(d);
    let mut jac = SMatrix::<f64, R, N>::zeros();
    for (r, o) in out.iter().enumerate() {
        let row = o.eps.unwrap_generic(Const::<N>, Const::<1>);
        for c in 0..N {
            jac[(r, c)] = row[c];
        }
    }
    (out.map(|o| o.re), jac)
}

/// The Hessian ∇²g(v) of a scalar function of one static vector.
pub fn seeded_hessian<const N: usize>(
    g: impl FnOnce(SVector<Dual2Vec<f64, Const<N>>, N>) -> Dual2Vec<f64, Const<N>>,
    v: &SVector<f64, N>,
) -> SMatrix<f64, N, N> {
    let mut d = v.map(Dual2Vec::from_re);
    for (i, di) in d.iter_mut().enumerate() {
        di.v1 = Derivative::derivative_generic(Const::<1>, Const::<N>, i);
    }
    g(d).v2.unwrap_generic(Const::<N>, Const::<N>)
}

/// λᵀf: the costate-weighted sum whose second derivatives the Hamiltonian needs.
pub fn weighted<S: Scalar, const N: usize>(f: SVector<S, N>, lambda: &SVector<f64, N>) -> S {
    f.iter()
        .zip(lambda.iter())
        .fold(S::from(0.0), |acc, (fj, l)| acc + *fj * *l)
}

/// Σⱼ λⱼ ∇²fⱼ(x, u) of `spec`, block by block.
pub fn weighted_hessian<
    M: ModelSpec<NX, NU, NY>,
    const NX: usize,
    const NU: usize,
    const NY: usize,
>(
    spec: &M,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    lambda: &SVector<f64, NX>,
) -> SecondOrder<NX, NU> {
    let xx = seeded_hessian(|x| weighted(spec.f(&x, &constant(u)), lambda), x);
    let uu = seeded_hessian(|u| weighted(spec.f(&constant(x), &u), lambda), u);
    // The mixed block: hyper-duals whose first part is seeded on x, second on u.
    let mut hx = x.map(HyperDualVec::<f64, Const<NX>, Const<NU>>::from_re);
    let mut hu = u.map(HyperDualVec::<f64, Const<NX>, Const<NU>>::from_re);
    for (i, xi) in hx.iter_mut().enumerate() {
        xi.eps1 = Derivative::derivative_generic(Const::<NX>, Const::<1>, i);
    }
    for (i, ui) in hu.iter_mut().enumerate() {
        ui.eps2 = Derivative::derivative_generic(Const::<1>, Const::<NU>, i);
    }
    let xu: SMatrix<f64, NX, NU> = weighted(spec.f(&hx, &hu), lambda)
        .eps1eps2
        .unwrap_generic(Const::<NX>, Const::<NU>);
    SecondOrder {
        xx,
        ux: xu.transpose(),
        uu,
    }
}

impl<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize> Model<NX, NU>
    for Auto<M, NX, NY>
{
    fn state_names(&self) -> [&'static str; NX] {
        M::STATES.map(|v| v.name)
    }
    fn input_names(&self) -> [&'static str; NU] {
        M::INPUTS.map(|v| v.name)
    }
    fn output_point(&self, x: &SVector<f64, NX>) -> Vector4<f64> {
        self.spec.point(&(x + self.origin))
    }
    fn f(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SVector<f64, NX> {
        self.spec.f(&(x + self.origin), u)
    }
    fn f_x(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SMatrix<f64, NX, NX> {
        self.f_and_jacobians(x, u).1
    }
    fn f_u(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SMatrix<f64, NX, NU> {
        self.f_and_jacobians(x, u).2
    }
    fn f_and_jacobians(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SVector<f64, NX>, SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
        jacobians(&self.spec, &(x + self.origin), u)
    }
    fn weighted_hessian(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        lambda: &SVector<f64, NX>,
    ) -> SecondOrder<NX, NU> {
        weighted_hessian(&self.spec, &(x + self.origin), u, lambda)
    }
    fn set_origin(&mut self, origin: &SVector<f64, NX>) {
        self.origin = *origin;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_support::assert_central_differences;
    use crate::model::{CartPole, KinematicUnicycle};

    /// f_x, f_u against central differences of f, and each block of the
    /// weighted Hessian against central differences of the weighted
    /// Jacobians: an independent check of what num-dual computes, on a model
    /// with products of trigonometric terms and a quotient (the cart-pole).
    fn check<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>(
        m: &M,
        x: SVector<f64, NX>,
        u: SVector<f64, NU>,
        lambda: SVector<f64, NX>,
    ) {
        let (_, fx, fu) = jacobians(m, &x, &u);
        assert_central_differences(|x| m.f(x, &u), &x, &fx, 1e-6, 1e-7, "f_x");
        assert_central_differences(|u| m.f(&x, u), &u, &fu, 1e-6, 1e-7, "f_u");
        let h = weighted_hessian(m, &x, &u, &lambda);
        // ∂/∂x of λᵀf_x (a row per x) is the xx block; of λᵀf_u, the ux block.
        let gx = |x: &SVector<f64, NX>, u: &SVector<f64, NU>| jacobians(m, x, u).1.tr_mul(&lambda);
        let gu = |x: &SVector<f64, NX>, u: &SVector<f64, NU>| jacobians(m, x, u).2.tr_mul(&lambda);
        assert_central_differences(|x| gx(x, &u), &x, &h.xx, 1e-6, 1e-6, "xx");
        assert_central_differences(|x| gu(x, &u), &x, &h.ux, 1e-6, 1e-6, "ux");
        assert_central_differences(|u| gu(&x, u), &u, &h.uu, 1e-6, 1e-6, "uu");
    }

    #[test]
    fn automatic_derivatives_match_central_differences() {
        check(
            &CartPole::default(),
            SVector::from([0.3, 2.1, -0.7, 1.3]),
            SVector::from([4.0]),
            SVector::from([0.5, -1.1, 0.2, 0.8]),
        );
        check(
            &KinematicUnicycle {
                la: 0.3,
                law_gain: 1.0,
            },
            SVector::from([0.3, -1.2, 0.7]),
            SVector::from([0.9, -0.4]),
            SVector::from([0.5, -1.1, 0.2]),
        );
    }

    /// The shifted model is the model at x + origin.
    #[test]
    fn the_origin_shifts_the_state() {
        let mut m = Auto::<CartPole, 4, 4>::new(CartPole::default());
        let (x, u) = (SVector::from([0.1, 0.2, 0.3, 0.4]), SVector::from([1.0]));
        let origin = SVector::from([1.0, -0.5, 0.0, 0.25]);
        m.set_origin(&origin);
        assert_eq!(Model::f(&m, &x, &u), m.spec.f(&(x + origin), &u));
    }
}
