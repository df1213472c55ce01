//! The planar double integrator of the paper's eq. 20: the unicycle's output
//! point after feedback linearization. State (x1, x2, x3, x4) = (pₓ, ṗₓ, p_y, ṗ_y),
//! input (u1, u2) = p̈.

use super::{LinearModel, Model, SecondOrder};
use nalgebra::{SMatrix, SVector, matrix};

/// ẋ1 = x2, ẋ2 = u1, ẋ3 = x4, ẋ4 = u2.
#[derive(Clone, Copy, Debug, Default)]
pub struct DoubleIntegrator;

impl Model<4, 2> for DoubleIntegrator {
    fn state_names(&self) -> [&'static str; 4] {
        ["x1", "x2", "x3", "x4"]
    }
    fn input_names(&self) -> [&'static str; 2] {
        ["u1", "u2"]
    }
    fn output_point(&self, x: &SVector<f64, 4>) -> nalgebra::Vector4<f64> {
        *x
    }
    fn f(&self, x: &SVector<f64, 4>, u: &SVector<f64, 2>) -> SVector<f64, 4> {
        SVector::from([x[1], u[0], x[3], u[1]])
    }
    fn f_x(&self, _: &SVector<f64, 4>, _: &SVector<f64, 2>) -> SMatrix<f64, 4, 4> {
        self.a()
    }
    fn f_u(&self, _: &SVector<f64, 4>, _: &SVector<f64, 2>) -> SMatrix<f64, 4, 2> {
        self.b()
    }
    fn weighted_hessian(
        &self,
        _: &SVector<f64, 4>,
        _: &SVector<f64, 2>,
        _: &SVector<f64, 4>,
    ) -> SecondOrder<4, 2> {
        SecondOrder::zeros()
    }
}

impl LinearModel<4, 2> for DoubleIntegrator {
    fn a(&self) -> SMatrix<f64, 4, 4> {
        matrix![0.0, 1.0, 0.0, 0.0;
                0.0, 0.0, 0.0, 0.0;
                0.0, 0.0, 0.0, 1.0;
                0.0, 0.0, 0.0, 0.0]
    }
    fn b(&self) -> SMatrix<f64, 4, 2> {
        matrix![0.0, 0.0;
                1.0, 0.0;
                0.0, 0.0;
                0.0, 1.0]
    }
}
