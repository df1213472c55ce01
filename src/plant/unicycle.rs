//! The full unicycle (x, y, θ, v, ω; inputs F, τ) with the disturbance on its
//! output point, in two harnesses: [`UnicyclePlant`] is driven through the
//! output-point feedback linearization (eq. 21) at every tick and read in
//! output coordinates — eq. 22 up to the error of holding F and τ over a tick;
//! [`DirectUnicyclePlant`] takes F and τ from a controller that plans on the
//! unicycle itself.

use super::{Disturbance, Plant};
use crate::model::{Model, Unicycle, rk4_step};
use nalgebra::{SVector, Vector2, Vector4};

/// The robot's state and its integration under held actuators.
#[derive(Clone, Debug)]
struct Body {
    model: Unicycle,
    s: SVector<f64, 5>,
    disturbance: Disturbance,
    substeps: u32,
    max_g: f64,
}

impl Body {
    fn new(
        model: Unicycle,
        p0: Vector4<f64>,
        theta0: f64,
        disturbance: Disturbance,
        substeps: u32,
    ) -> Self {
        Self {
            s: model.from_output(&p0, theta0),
            model,
            disturbance,
            substeps: substeps.max(1),
            max_g: 0.0,
        }
    }

    /// Integrates over [t, t + dt] with (F, τ) = `act` held.
    fn integrate(&mut self, t: f64, dt: f64, act: &Vector2<f64>) {
        let (m, d) = (self.model, self.disturbance);
        let h = dt / self.substeps as f64;
        let mut max_g = self.max_g;
        for k in 0..self.substeps {
            let t0 = t + k as f64 * h;
            self.s = rk4_step(
                |t, s| {
                    let g = d.accel(t, &m.output(s));
                    max_g = max_g.max(g.norm());
                    m.f(s, act) + m.output_acceleration(s, &g)
                },
                t0,
                &self.s,
                h,
            );
        }
        self.max_g = max_g;
    }
}

/// The unicycle driven through the feedback linearization, seen as its output point.
#[derive(Clone, Debug)]
pub struct UnicyclePlant {
    body: Body,
    actuators: Vector2<f64>,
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
            body: Body::new(model, p0, theta0, disturbance, substeps),
            actuators: Vector2::zeros(),
        }
    }
}

impl Plant<4, 2> for UnicyclePlant {
    fn measure(&self) -> Vector4<f64> {
        self.body.model.output(&self.body.s)
    }
    fn advance(&mut self, t: f64, dt: f64, u: &Vector2<f64>) {
        // Eq. 21 from the state measured at the tick, then held like a DAC.
        self.actuators = self.body.model.linearizing_input(&self.body.s, u);
        let act = self.actuators;
        self.body.integrate(t, dt, &act);
    }
    fn own_names(&self) -> &'static [&'static str] {
        &["x", "y", "theta", "v", "omega", "F", "tau"]
    }
    fn write_own_state(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.body.s.as_slice());
    }
    fn write_own_input(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.actuators.as_slice());
    }
    fn max_disturbance(&self) -> f64 {
        self.body.max_g
    }
}

/// The unicycle driven directly by (F, τ), measured in full; it reports its
/// output point too, so traces compare with the paper's figures.
#[derive(Clone, Debug)]
pub struct DirectUnicyclePlant {
    body: Body,
}

impl DirectUnicyclePlant {
    /// Starts with output state `p0` (pₓ, ṗₓ, p_y, ṗ_y) and heading `theta0`.
    pub fn new(
        model: Unicycle,
        p0: Vector4<f64>,
        theta0: f64,
        disturbance: Disturbance,
        substeps: u32,
    ) -> Self {
        Self {
            body: Body::new(model, p0, theta0, disturbance, substeps),
        }
    }
}

impl Plant<5, 2> for DirectUnicyclePlant {
    fn measure(&self) -> SVector<f64, 5> {
        self.body.s
    }
    fn advance(&mut self, t: f64, dt: f64, u: &Vector2<f64>) {
        self.body.integrate(t, dt, u);
    }
    fn own_names(&self) -> &'static [&'static str] {
        &["x1", "x2", "x3", "x4"]
    }
    fn write_own_state(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.body.model.output(&self.body.s).as_slice());
    }
    fn write_own_input(&self, _: &mut Vec<f64>) {}
    fn max_disturbance(&self) -> f64 {
        self.body.max_g
    }
}
