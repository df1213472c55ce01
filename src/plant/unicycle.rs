//! The full unicycle (x, y, θ, v, ω; inputs F, τ) driven through the
//! output-point feedback linearization, with the disturbance on the output
//! point. Read in output coordinates it is eq. 22, up to the error of holding
//! F and τ over a tick.

use super::{Disturbance, Plant};
use crate::model::{Model, Unicycle, rk4_step};
use nalgebra::{SVector, Vector2, Vector4};

/// The unicycle plant.
#[derive(Clone, Debug)]
pub struct UnicyclePlant {
    model: Unicycle,
    s: SVector<f64, 5>,
    actuators: Vector2<f64>,
    disturbance: Disturbance,
    substeps: u32,
    max_g: f64,
}

impl UnicyclePlant {
    /// Starts with output state `p0` (pₓ, ṗₓ, p_y, ṗ_y) and heading `theta0`.
    pub fn new(
        model: Unicycle,
        p0: Vector4<f64>,
        theta0: f64,
        disturbance: Disturbance,
        substeps: u32,
    ) -> Self {
        Self {
            s: model.from_output(&p0, theta0),
            model,
            actuators: Vector2::zeros(),
            disturbance,
            substeps: substeps.max(1),
            max_g: 0.0,
        }
    }

    /// The full state (x, y, θ, v, ω).
    pub fn state(&self) -> SVector<f64, 5> {
        self.s
    }
}

impl Plant<4, 2> for UnicyclePlant {
    fn measure(&self) -> Vector4<f64> {
        self.model.output(&self.s)
    }
    fn advance(&mut self, t: f64, dt: f64, u: &Vector2<f64>) {
        // Eq. 21 from the state measured at the tick, then held like a DAC.
        self.actuators = self.model.linearizing_input(&self.s, u);
        let (m, d, act) = (self.model, self.disturbance, self.actuators);
        let h = dt / self.substeps as f64;
        let mut max_g = self.max_g;
        for k in 0..self.substeps {
            let t0 = t + k as f64 * h;
            self.s = rk4_step(
                |t, s| {
                    let g = d.accel(t, &m.output(s));
                    max_g = max_g.max(g.norm());
                    m.f(s, &act) + m.output_acceleration(s, &g)
                },
                t0,
                &self.s,
                h,
            );
        }
        self.max_g = max_g;
    }
    fn own_names(&self) -> &'static [&'static str] {
        &["x", "y", "theta", "v", "omega", "F", "tau"]
    }
    fn write_own_state(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.s.as_slice());
    }
    fn write_own_input(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.actuators.as_slice());
    }
    fn max_disturbance(&self) -> f64 {
        self.max_g
    }
}
