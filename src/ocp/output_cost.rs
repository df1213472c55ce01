//! The paper's cost on the unicycle's output point, for planning directly on
//! the unicycle: ℓ = Δ(yᵀQy + uᵀRu), φ = y_NᵀP y_N with y = (pₓ, ṗₓ, p_y, ṗ_y)
//! the output point's position and velocity. With y nonlinear in the state,
//! the Hessians carry the output map's curvature weighted by ∂ℓ/∂y.

use super::Cost;
use crate::model::{SecondOrder, Unicycle};
use nalgebra::{SMatrix, SVector, Vector4};

/// The output-point cost of the unicycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputCost {
    /// The robot (for its output map).
    pub model: Unicycle,
    /// Weight of (pₓ, ṗₓ, p_y, ṗ_y).
    pub q: SMatrix<f64, 4, 4>,
    /// Weight of the inputs (F, τ).
    pub r: SMatrix<f64, 2, 2>,
    /// Terminal weight of the output.
    pub p: SMatrix<f64, 4, 4>,
    /// The grid step Δ (the stage cost integrates over it by the rectangle rule).
    pub dt: f64,
}

impl OutputCost {
    /// yᵀWy.
    fn value(&self, s: &SVector<f64, 5>, w: &SMatrix<f64, 4, 4>) -> f64 {
        let y: Vector4<f64> = self.model.output(s);
        y.dot(&(w * y))
    }

    /// yᵀWy and its gradient and Hessian in the state.
    fn quadratic(
        &self,
        s: &SVector<f64, 5>,
        w: &SMatrix<f64, 4, 4>,
    ) -> (f64, SVector<f64, 5>, SMatrix<f64, 5, 5>) {
        let (y, j, curvature) = self.model.output_derivatives(s, |y| 2.0 * (w * y));
        let wy = w * y;
        let hess = 2.0 * j.tr_mul(&(w * j)) + curvature;
        (y.dot(&wy), 2.0 * j.tr_mul(&wy), hess)
    }
}

impl Cost<5, 2> for OutputCost {
    fn stage(&self, x: &SVector<f64, 5>, u: &SVector<f64, 2>) -> f64 {
        self.dt * (self.value(x, &self.q) + u.dot(&(self.r * u)))
    }
    fn stage_grad(
        &self,
        x: &SVector<f64, 5>,
        u: &SVector<f64, 2>,
    ) -> (SVector<f64, 5>, SVector<f64, 2>) {
        (
            self.dt * self.quadratic(x, &self.q).1,
            2.0 * self.dt * (self.r * u),
        )
    }
    fn stage_hess(&self, x: &SVector<f64, 5>, _: &SVector<f64, 2>) -> SecondOrder<5, 2> {
        SecondOrder {
            xx: self.dt * self.quadratic(x, &self.q).2,
            ux: SMatrix::zeros(),
            uu: 2.0 * self.dt * self.r,
        }
    }
    fn stage_derivatives(
        &self,
        x: &SVector<f64, 5>,
        u: &SVector<f64, 2>,
    ) -> (SVector<f64, 5>, SVector<f64, 2>, SecondOrder<5, 2>) {
        let (_, gx, hxx) = self.quadratic(x, &self.q);
        let hess = SecondOrder {
            xx: self.dt * hxx,
            ux: SMatrix::zeros(),
            uu: 2.0 * self.dt * self.r,
        };
        (self.dt * gx, 2.0 * self.dt * (self.r * u), hess)
    }
    fn terminal(&self, x: &SVector<f64, 5>) -> f64 {
        self.value(x, &self.p)
    }
    fn terminal_grad(&self, x: &SVector<f64, 5>) -> SVector<f64, 5> {
        self.quadratic(x, &self.p).1
    }
    fn terminal_hess(&self, x: &SVector<f64, 5>) -> SMatrix<f64, 5, 5> {
        self.quadratic(x, &self.p).2
    }
}
