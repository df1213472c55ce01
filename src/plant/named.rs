//! The plant of a named model: the model's own vector field with the
//! plant's parameters (a heavier cart than the controller believes, say),
//! plus the disturbance, integrated by RK4.

use super::{Disturbance, Plant};
use crate::model::{ModelSpec, rk4_step};
use nalgebra::SVector;

/// ẋ = f(x, u; p_plant) + g, the disturbance's acceleration components added
/// to the derivatives of the states the model names ([`ModelSpec::DISTURBED`]);
/// g is evaluated at the model's regulated point.
#[derive(Clone, Debug)]
pub struct NamedPlant<M, const NX: usize, const NY: usize> {
    model: M,
    x: SVector<f64, NX>,
    disturbance: Disturbance,
    substeps: u32,
    max_g: f64,
}

impl<M, const NX: usize, const NY: usize> NamedPlant<M, NX, NY> {
    /// `model` at `x0`; each `advance` takes `substeps` RK4 steps.
    pub fn new(model: M, x0: SVector<f64, NX>, disturbance: Disturbance, substeps: u32) -> Self {
        Self {
            model,
            x: x0,
            disturbance,
            substeps: substeps.max(1),
            max_g: 0.0,
        }
    }
}

impl<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize> Plant<NX, NU>
    for NamedPlant<M, NX, NY>
{
    fn measure(&self) -> SVector<f64, NX> {
        self.x
    }
    fn advance(&mut self, t: f64, dt: f64, u: &SVector<f64, NU>) {
        let h = dt / self.substeps as f64;
        let (d, m) = (self.disturbance, &self.model);
        let mut max_g = self.max_g;
        for s in 0..self.substeps {
            let t0 = t + s as f64 * h;
            self.x = rk4_step(
                |t, x| {
                    let mut dx = m.f(x, u);
                    if d != Disturbance::None {
                        let g = d.accel(t, &m.point(x));
                        max_g = max_g.max(g.norm());
                        for (k, &i) in M::DISTURBED.iter().take(2).enumerate() {
                            dx[i] += g[k];
                        }
                    }
                    dx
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
    fn twin(&self, x: &SVector<f64, NX>) -> Option<Box<dyn Plant<NX, NU> + Send>> {
        let model = self.model.clone();
        Some(Box::new(Self::new(
            model,
            *x,
            self.disturbance,
            self.substeps,
        )))
    }
}
