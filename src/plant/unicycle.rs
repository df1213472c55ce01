//! The full unicycle (x, y, θ, v, ω; inputs F, τ) with the disturbance on its
//! output point, in two harnesses: [`UnicyclePlant`] is driven through the
//! output-point feedback linearization (eq. 21) at every tick and read in
//! output coordinates — eq. 22 up to the error of holding F and τ over a tick;
//! [`DirectUnicyclePlant`] takes F and τ from a controller that plans on the
//! unicycle itself. The robot and its integration are one
//! [`HarnessedUnicycle`]; a [`Harness`] says only what differs: how the
//! controller's input becomes (F, τ) and how the robot is read.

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

/// How a controller with NX states reaches the unicycle: what it measures,
/// how its input becomes the actuators (F, τ), and what the trace shows of
/// the robot beyond the controller's coordinates.
pub trait Harness<const NX: usize>: Default + Send + 'static {
    /// The controller's coordinates of the robot's state `s`.
    fn measure(model: &Unicycle, s: &SVector<f64, 5>) -> SVector<f64, NX>;
    /// (F, τ) for the controller's input `u` at the state `s`, held over a tick.
    fn actuate(&mut self, model: &Unicycle, s: &SVector<f64, 5>, u: &Vector2<f64>) -> Vector2<f64>;
    /// Names of the plant's own states and actuators (see [`Plant::own_names`]).
    const OWN_NAMES: &'static [&'static str];
    /// Appends the plant's own states, in the order of `OWN_NAMES`.
    fn write_own_state(model: &Unicycle, s: &SVector<f64, 5>, out: &mut Vec<f64>);
    /// Appends the actuators of the last tick, after the own states.
    fn write_own_input(&self, out: &mut Vec<f64>);
    /// The robot's state whose controller coordinates are `x`, its heading
    /// `theta` where `x` leaves it open.
    fn place(model: &Unicycle, x: &SVector<f64, NX>, theta: f64) -> SVector<f64, 5>;
}

/// The unicycle under a [`Harness`].
#[derive(Clone, Debug)]
pub struct HarnessedUnicycle<H> {
    body: Body,
    harness: H,
}

impl<H: Default> HarnessedUnicycle<H> {
    /// Starts with output state `p0` (pₓ, ṗₓ, p_y, ṗ_y) and heading `theta0`.
    pub fn new(
        model: Unicycle,
        p0: Vector4<f64>,
        theta0: f64,
        disturbance: Disturbance,
        substeps: u32,
    ) -> Self {
        Self {
            body: Body {
                s: model.from_output(&p0, theta0),
                model,
                disturbance,
                substeps: substeps.max(1),
                max_g: 0.0,
            },
            harness: H::default(),
        }
    }
}

impl<H: Harness<NX>, const NX: usize> Plant<NX, 2> for HarnessedUnicycle<H> {
    fn measure(&self) -> SVector<f64, NX> {
        H::measure(&self.body.model, &self.body.s)
    }
    fn advance(&mut self, t: f64, dt: f64, u: &Vector2<f64>) {
        let act = self.harness.actuate(&self.body.model, &self.body.s, u);
        self.body.integrate(t, dt, &act);
    }
    fn own_names(&self) -> &'static [&'static str] {
        H::OWN_NAMES
    }
    fn write_own_state(&self, out: &mut Vec<f64>) {
        H::write_own_state(&self.body.model, &self.body.s, out);
    }
    fn write_own_input(&self, out: &mut Vec<f64>) {
        self.harness.write_own_input(out);
    }
    fn max_disturbance(&self) -> f64 {
        self.body.max_g
    }
    fn twin(&self, x: &SVector<f64, NX>) -> Option<Box<dyn Plant<NX, 2> + Send>> {
        let mut body = self.body.clone();
        body.s = H::place(&body.model, x, body.s[2]);
        body.max_g = 0.0;
        Some(Box::new(Self {
            body,
            harness: H::default(),
        }))
    }
}

/// The harness of the paper's controller: its input (the output point's
/// acceleration) goes through the feedback linearization (eq. 21), and the
/// robot is read as its output point; the trace shows the robot's state and
/// the actuators.
#[derive(Clone, Copy, Debug, Default)]
pub struct Linearized {
    actuators: Vector2<f64>,
}

impl Harness<4> for Linearized {
    fn measure(model: &Unicycle, s: &SVector<f64, 5>) -> Vector4<f64> {
        model.output(s)
    }
    fn actuate(&mut self, model: &Unicycle, s: &SVector<f64, 5>, u: &Vector2<f64>) -> Vector2<f64> {
        // Eq. 21 from the state measured at the tick, then held like a DAC.
        self.actuators = model.linearizing_input(s, u);
        self.actuators
    }
    const OWN_NAMES: &'static [&'static str] = &["x", "y", "theta", "v", "omega", "F", "tau"];
    fn write_own_state(_: &Unicycle, s: &SVector<f64, 5>, out: &mut Vec<f64>) {
        out.extend_from_slice(s.as_slice());
    }
    fn write_own_input(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.actuators.as_slice());
    }
    fn place(model: &Unicycle, x: &Vector4<f64>, theta: f64) -> SVector<f64, 5> {
        model.from_output(x, theta)
    }
}

/// The harness of a controller that plans on the unicycle itself: (F, τ)
/// directly, the robot measured in full; the trace shows its output point
/// too, so traces compare with the paper's figures.
#[derive(Clone, Copy, Debug, Default)]
pub struct Direct;

impl Harness<5> for Direct {
    fn measure(_: &Unicycle, s: &SVector<f64, 5>) -> SVector<f64, 5> {
        *s
    }
    fn actuate(&mut self, _: &Unicycle, _: &SVector<f64, 5>, u: &Vector2<f64>) -> Vector2<f64> {
        *u
    }
    const OWN_NAMES: &'static [&'static str] = &["x1", "x2", "x3", "x4"];
    fn write_own_state(model: &Unicycle, s: &SVector<f64, 5>, out: &mut Vec<f64>) {
        out.extend_from_slice(model.output(s).as_slice());
    }
    fn write_own_input(&self, _: &mut Vec<f64>) {}
    fn place(_: &Unicycle, x: &SVector<f64, 5>, _: f64) -> SVector<f64, 5> {
        *x
    }
}

/// The unicycle driven through the feedback linearization, seen as its output point.
pub type UnicyclePlant = HarnessedUnicycle<Linearized>;

/// The unicycle driven directly by (F, τ), measured in full.
pub type DirectUnicyclePlant = HarnessedUnicycle<Direct>;
