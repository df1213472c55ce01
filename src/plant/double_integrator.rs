//! The paper's eq. 22: the double integrator plus a disturbance on the
//! accelerations.

use super::{Disturbance, Plant};
use crate::model::rk4_step;
use nalgebra::{Vector2, Vector4};

/// ẋ1 = x2, ẋ2 = u1 + g1, ẋ3 = x4, ẋ4 = u2 + g2.
#[derive(Clone, Debug)]
pub struct DoubleIntegratorPlant {
    x: Vector4<f64>,
    disturbance: Disturbance,
    substeps: u32,
    max_g: f64,
}

impl DoubleIntegratorPlant {
    /// Starts at `x0`; each `advance` takes `substeps` RK4 steps.
    pub fn new(x0: Vector4<f64>, disturbance: Disturbance, substeps: u32) -> Self {
        Self {
            x: x0,
            disturbance,
            substeps: substeps.max(1),
            max_g: 0.0,
        }
    }
}

impl Plant<4, 2> for DoubleIntegratorPlant {
    fn measure(&self) -> Vector4<f64> {
        self.x
    }
    fn advance(&mut self, t: f64, dt: f64, u: &Vector2<f64>) {
        let h = dt / self.substeps as f64;
        let d = self.disturbance;
        let mut max_g = self.max_g;
        for s in 0..self.substeps {
            let t0 = t + s as f64 * h;
            self.x = rk4_step(
                |t, x| {
                    let g = d.accel(t, x);
                    max_g = max_g.max(g.norm());
                    Vector4::new(x[1], u[0] + g[0], x[3], u[1] + g[1])
                },
                t0,
                &self.x,
                h,
            );
        }
        self.max_g = max_g;
    }
    fn own_names(&self) -> &'static [&'static str] {
        &[]
    }
    fn write_own_state(&self, _: &mut Vec<f64>) {}
    fn write_own_input(&self, _: &mut Vec<f64>) {}
    fn max_disturbance(&self) -> f64 {
        self.max_g
    }
    fn twin(&self, x: &Vector4<f64>) -> Option<Box<dyn Plant<4, 2> + Send>> {
        Some(Box::new(Self::new(*x, self.disturbance, self.substeps)))
    }
}
