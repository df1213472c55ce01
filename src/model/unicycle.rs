//! The unicycle robot of the paper's eqs. 18-19 and its output point (eq. 21).
//!
//! State (x, y, θ, v, ω), inputs (F, τ). The output point p = (x + L_a cosθ,
//! y + L_a sinθ) has ṗ = Rot(θ)[v, L_a ω]ᵀ and p̈ = Rot(θ)[v̇ − L_a ω², vω + L_a ω̇]ᵀ,
//! so choosing F and τ by [`Unicycle::linearizing_input`] makes p̈ equal any
//! requested acceleration: the double integrator of eq. 20.

use super::{Model, SecondOrder};
use nalgebra::{SMatrix, SVector, Vector2, Vector4};

/// Physical parameters of the unicycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnicycleParams {
    /// Mass M.
    pub mass: f64,
    /// Moment of inertia J about the vertical axis.
    pub inertia: f64,
    /// Distance L_a from the wheel axis midpoint to the output point.
    pub la: f64,
}

/// The unicycle model ẋ = v cosθ, ẏ = v sinθ, θ̇ = ω, M v̇ = F, J ω̇ = τ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unicycle {
    /// Its parameters.
    pub params: UnicycleParams,
}

/// Rot(θ)ᵀ a: a planar vector expressed in the body frame.
fn to_body(theta: f64, a: &Vector2<f64>) -> Vector2<f64> {
    let (s, c) = theta.sin_cos();
    Vector2::new(c * a[0] + s * a[1], -s * a[0] + c * a[1])
}

impl Unicycle {
    /// The output-point coordinates (pₓ, ṗₓ, p_y, ṗ_y) of a unicycle state.
    pub fn output(&self, s: &SVector<f64, 5>) -> Vector4<f64> {
        self.output_at(s, s[2].sin_cos())
    }

    fn output_at(&self, s: &SVector<f64, 5>, (sn, c): (f64, f64)) -> Vector4<f64> {
        let la = self.params.la;
        let (v, w) = (s[3], s[4]);
        Vector4::new(
            s[0] + la * c,
            v * c - la * w * sn,
            s[1] + la * sn,
            v * sn + la * w * c,
        )
    }

    /// ∂y/∂s of the output map y = [`Unicycle::output`].
    pub fn output_jacobian(&self, s: &SVector<f64, 5>) -> SMatrix<f64, 4, 5> {
        self.output_jacobian_at(s, s[2].sin_cos())
    }

    fn output_jacobian_at(&self, s: &SVector<f64, 5>, (sn, c): (f64, f64)) -> SMatrix<f64, 4, 5> {
        let la = self.params.la;
        let (v, w) = (s[3], s[4]);
        let mut j = SMatrix::zeros();
        j[(0, 0)] = 1.0;
        j[(0, 2)] = -la * sn;
        j[(1, 2)] = -v * sn - la * w * c;
        j[(1, 3)] = c;
        j[(1, 4)] = -la * sn;
        j[(2, 1)] = 1.0;
        j[(2, 2)] = la * c;
        j[(3, 2)] = v * c - la * w * sn;
        j[(3, 3)] = sn;
        j[(3, 4)] = la * c;
        j
    }

    /// Σⱼ wⱼ ∇²yⱼ(s): the weighted second derivatives of the output map (only
    /// θ enters nonlinearly, so only the θ row and column are non-zero).
    pub fn output_weighted_hessian(
        &self,
        s: &SVector<f64, 5>,
        w: &Vector4<f64>,
    ) -> SMatrix<f64, 5, 5> {
        self.output_weighted_hessian_at(s, w, s[2].sin_cos())
    }

    /// y, ∂y/∂s and (for the weight `w(y)`) Σⱼ wⱼ ∇²yⱼ, sharing one sin_cos.
    pub fn output_derivatives(
        &self,
        s: &SVector<f64, 5>,
        w: impl Fn(&Vector4<f64>) -> Vector4<f64>,
    ) -> (Vector4<f64>, SMatrix<f64, 4, 5>, SMatrix<f64, 5, 5>) {
        let sc = s[2].sin_cos();
        let y = self.output_at(s, sc);
        (
            y,
            self.output_jacobian_at(s, sc),
            self.output_weighted_hessian_at(s, &w(&y), sc),
        )
    }

    fn output_weighted_hessian_at(
        &self,
        s: &SVector<f64, 5>,
        w: &Vector4<f64>,
        (sn, c): (f64, f64),
    ) -> SMatrix<f64, 5, 5> {
        let la = self.params.la;
        let (v, om) = (s[3], s[4]);
        let mut h = SMatrix::zeros();
        h[(2, 2)] = -w[0] * la * c + w[1] * (-v * c + la * om * sn) - w[2] * la * sn
            + w[3] * (-v * sn - la * om * c);
        let tv = -w[1] * sn + w[3] * c;
        let tw = -w[1] * la * c - w[3] * la * sn;
        h[(2, 3)] = tv;
        h[(3, 2)] = tv;
        h[(2, 4)] = tw;
        h[(4, 2)] = tw;
        h
    }

    /// The unicycle state with output point `p` (pₓ, ṗₓ, p_y, ṗ_y) and heading θ:
    /// the inverse of [`Unicycle::output`] for a given θ.
    pub fn from_output(&self, p: &Vector4<f64>, theta: f64) -> SVector<f64, 5> {
        let la = self.params.la;
        let body = to_body(theta, &Vector2::new(p[1], p[3]));
        SVector::from([
            p[0] - la * theta.cos(),
            p[2] - la * theta.sin(),
            theta,
            body[0],
            body[1] / la,
        ])
    }

    /// Eq. 21: the force and torque (F, τ) that make the output point's
    /// acceleration equal `u`, from the measured θ, v, ω.
    pub fn linearizing_input(&self, s: &SVector<f64, 5>, u: &Vector2<f64>) -> Vector2<f64> {
        let UnicycleParams { mass, inertia, la } = self.params;
        let (theta, v, w) = (s[2], s[3], s[4]);
        let body = to_body(theta, u);
        Vector2::new(
            mass * (la * w * w + body[0]),
            inertia / la * (-v * w + body[1]),
        )
    }

    /// The contribution to ṡ of an acceleration `g` acting on the output point:
    /// v̇ += (Rot(θ)ᵀg)₁, ω̇ += (Rot(θ)ᵀg)₂ / L_a.
    pub fn output_acceleration(&self, s: &SVector<f64, 5>, g: &Vector2<f64>) -> SVector<f64, 5> {
        let body = to_body(s[2], g);
        SVector::from([0.0, 0.0, 0.0, body[0], body[1] / self.params.la])
    }
}

impl Model<5, 2> for Unicycle {
    fn state_names(&self) -> [&'static str; 5] {
        ["x", "y", "theta", "v", "omega"]
    }
    fn input_names(&self) -> [&'static str; 2] {
        ["F", "tau"]
    }
    fn output_point(&self, s: &SVector<f64, 5>) -> Vector4<f64> {
        self.output(s)
    }
    fn f(&self, s: &SVector<f64, 5>, u: &SVector<f64, 2>) -> SVector<f64, 5> {
        let (sn, c) = s[2].sin_cos();
        SVector::from([
            s[3] * c,
            s[3] * sn,
            s[4],
            u[0] / self.params.mass,
            u[1] / self.params.inertia,
        ])
    }
    fn f_x(&self, s: &SVector<f64, 5>, u: &SVector<f64, 2>) -> SMatrix<f64, 5, 5> {
        self.f_and_jacobians(s, u).1
    }
    fn f_u(&self, _: &SVector<f64, 5>, _: &SVector<f64, 2>) -> SMatrix<f64, 5, 2> {
        let mut b = SMatrix::zeros();
        b[(3, 0)] = 1.0 / self.params.mass;
        b[(4, 1)] = 1.0 / self.params.inertia;
        b
    }
    fn f_and_jacobians(
        &self,
        s: &SVector<f64, 5>,
        u: &SVector<f64, 2>,
    ) -> (SVector<f64, 5>, SMatrix<f64, 5, 5>, SMatrix<f64, 5, 2>) {
        // One sin_cos for all three (it dominates the cost of a step).
        let (sn, c) = s[2].sin_cos();
        let (v, p) = (s[3], self.params);
        let f = SVector::from([v * c, v * sn, s[4], u[0] / p.mass, u[1] / p.inertia]);
        let mut a = SMatrix::zeros();
        a[(0, 2)] = -v * sn;
        a[(0, 3)] = c;
        a[(1, 2)] = v * c;
        a[(1, 3)] = sn;
        a[(2, 4)] = 1.0;
        (f, a, self.f_u(s, u))
    }
    fn weighted_hessian(
        &self,
        s: &SVector<f64, 5>,
        _: &SVector<f64, 2>,
        lambda: &SVector<f64, 5>,
    ) -> SecondOrder<5, 2> {
        let (sn, c) = s[2].sin_cos();
        let v = s[3];
        let mut h = SecondOrder::zeros();
        // f₁ = v cosθ and f₂ = v sinθ are the only nonlinear components.
        h.xx[(2, 2)] = -lambda[0] * v * c - lambda[1] * v * sn;
        let cross = -lambda[0] * sn + lambda[1] * c;
        h.xx[(2, 3)] = cross;
        h.xx[(3, 2)] = cross;
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_support::{assert_central_differences, point, robot};

    #[test]
    fn jacobians_match_central_differences() {
        let m = robot();
        let (s, u, _) = point();
        let (f, fx, fu) = m.f_and_jacobians(&s, &u);
        assert_eq!((f, fx, fu), (m.f(&s, &u), m.f_x(&s, &u), m.f_u(&s, &u)));
        let e = 1e-6;
        let (fx, fu) = (m.f_x(&s, &u), m.f_u(&s, &u));
        assert_central_differences(|s| m.f(s, &u), &s, &fx, e, 1e-8, "f_x");
        assert_central_differences(|u| m.f(&s, u), &u, &fu, e, 1e-8, "f_u");
    }

    #[test]
    fn weighted_hessian_matches_differences_of_the_jacobian() {
        let m = robot();
        let (s, u, lam) = point();
        let h = m.weighted_hessian(&s, &u, &lam);
        let g = |s: &SVector<f64, 5>| m.f_x(s, &u).transpose() * lam;
        assert_central_differences(g, &s, &h.xx, 1e-6, 1e-7, "xx");
        assert_eq!(h.ux, SMatrix::<f64, 2, 5>::zeros());
        assert_eq!(h.uu, SMatrix::<f64, 2, 2>::zeros());
    }

    #[test]
    fn output_derivatives_match_central_differences() {
        let m = robot();
        let (s, _, _) = point();
        let (j, e) = (m.output_jacobian(&s), 1e-6);
        let w = Vector4::new(0.7, -1.3, 0.4, 2.1);
        let h = m.output_weighted_hessian(&s, &w);
        assert_central_differences(|s| m.output(s), &s, &j, e, 1e-8, "jacobian");
        let g = |s: &SVector<f64, 5>| m.output_jacobian(s).tr_mul(&w);
        assert_central_differences(g, &s, &h, e, 1e-7, "hessian");
    }

    #[test]
    fn output_map_round_trips_and_linearization_gives_requested_acceleration() {
        let m = robot();
        let (s, _, _) = point();
        let p = m.output(&s);
        assert!((m.from_output(&p, s[2]) - s).amax() < 1e-12);
        // p̈ by differentiating ṗ(s) along ṡ = f(s, F, τ) must equal u.
        let u = Vector2::new(0.7, -1.9);
        let ft = m.linearizing_input(&s, &u);
        let sdot = m.f(&s, &SVector::from([ft[0], ft[1]]));
        let e = 1e-6;
        let pdd = (m.output(&(s + sdot * e)) - m.output(&(s - sdot * e))) / (2.0 * e);
        assert!((pdd[1] - u[0]).abs() < 1e-7 && (pdd[3] - u[1]).abs() < 1e-7);
        // ṗ itself is consistent with the position rows.
        assert!((pdd[0] - p[1]).abs() < 1e-7 && (pdd[2] - p[3]).abs() < 1e-7);
        // An acceleration on the output point moves p̈ by exactly that amount.
        let g = Vector2::new(-0.25, 0.6);
        let sdot_g = m.output_acceleration(&s, &g) + sdot;
        let pdd_g = (m.output(&(s + sdot_g * e)) - m.output(&(s - sdot_g * e))) / (2.0 * e);
        assert!((pdd_g[1] - u[0] - g[0]).abs() < 1e-7 && (pdd_g[3] - u[1] - g[1]).abs() < 1e-7);
    }
}
