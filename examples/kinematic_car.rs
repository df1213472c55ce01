//! Your own model: a car (the kinematic bicycle), the file `rhcd new model
//! NAME` writes as NAME/src/main.rs. Edit the dynamics, parameters and
//! names below; rhcd differentiates f, builds the OCP, the plant and every
//! command (simulate, solve, run, plant, figures) from them:
//!
//!     cargo run --release -- simulate --config NAME.toml
//!
//! (In rhcd's own checkout this file is an example that CI builds:
//! `cargo run --release --example kinematic_car -- simulate --config
//! examples/kinematic_car.toml`.)
//!
//! A car needs one thing a drone does not: its own fallback law. At rest
//! its linearization cannot turn (the steering does nothing at v = 0), so
//! no LQR stabilizes it, and rhcd cannot design the law it falls back on
//! (and starts its first plan from) by itself. `terminal_law` below is that
//! law, and the config then takes its terminal cost as a matrix
//! (`ocp.terminal.kind = "matrix"`). A model whose linearization at its
//! equilibrium is stabilizable (a drone, a cart-pole) leaves `terminal_law`
//! out and gets an LQR law from rhcd.

use rhcd::assemble::{Builtin, Models};
use rhcd::model::{ModelSpec, Parameter, Scalar, Var};
use rhcd::nalgebra::{SVector, Vector2, Vector4};

/// The car's parameters, in the order of `PARAMETERS`.
#[derive(Clone, Copy, Debug)]
struct KinematicCar {
    /// Wheelbase L, m.
    wheelbase: f64,
    /// Distance of the regulated point ahead of the rear axle, m.
    la: f64,
}

impl KinematicCar {
    /// The regulated point, `la` ahead of the rear axle: unlike the axle
    /// itself it can be steered sideways, which the fallback law uses.
    fn ahead<S: Scalar>(&self, x: &SVector<S, 4>) -> SVector<S, 2> {
        SVector::from([x[0] + x[2].cos() * self.la, x[1] + x[2].sin() * self.la])
    }
}

/// The steering stops, rad (keep `control.input_min`/`input_max` alike).
const STEERING_LIMIT: f64 = 0.6;

// NX = 4 states, NU = 2 inputs, NY = 3 outputs (what `ocp.q` weighs).
impl ModelSpec<4, 2, 3> for KinematicCar {
    /// The name `model.kind` and `plant.kind` give in the config.
    const KIND: &'static str = "kinematic_car";
    const SUMMARY: &'static str = "a car (kinematic bicycle): acceleration and steering";
    const STATES: [Var; 4] = [
        Var::new("x", "m"),
        Var::new("y", "m"),
        Var::new("psi", "rad"),
        Var::new("v", "m/s"),
    ];
    const INPUTS: [Var; 2] = [Var::new("a", "m/s^2"), Var::new("delta", "rad")];
    const OUTPUTS: [Var; 3] = [
        Var::new("p_x", "m"),
        Var::new("p_y", "m"),
        Var::new("v", "m/s"),
    ];
    /// Each one a key of `[model]` (what the controller believes) and of
    /// `[plant]` (the simulated car), defaulting to `default`.
    const PARAMETERS: &'static [Parameter] = &[
        Parameter {
            name: "wheelbase",
            default: 2.5,
            unit: "m",
            meaning: "wheelbase L",
            range: (0.1, 20.0),
        },
        Parameter {
            name: "la",
            default: 1.0,
            unit: "m",
            meaning: "distance of the regulated point ahead of the rear axle",
            range: (0.01, 20.0),
        },
    ];
    /// `reference.waypoints` are points (p_x, p_y).
    const SETPOINT: &'static [Var] = &[Var::new("p_x", "m"), Var::new("p_y", "m")];
    /// The heading psi is an angle: a car that has driven a full circle
    /// faces the way it did.
    const ANGLES: &'static [usize] = &[2];
    /// `[disturbance]` pushes on x and y.
    const DISTURBED: &'static [usize] = &[0, 1];
    /// Its law's three-point turns are not always the cheapest way round: a
    /// cold solve also starts from every state held at x0 and keeps the
    /// cheaper (from 3 of 24 states the law's start alone ended above it).
    const BOTH_COLD_STARTS: bool = true;

    fn new(p: &[f64]) -> Result<Self, String> {
        if p.iter().any(|v| *v <= 0.0) {
            return Err("must be positive".into());
        }
        Ok(Self {
            wheelbase: p[0],
            la: p[1],
        })
    }

    /// ẋ = v cos ψ, ẏ = v sin ψ, ψ̇ = v tan δ / L, v̇ = a; written once over
    /// a generic scalar, so rhcd gets its derivatives exactly.
    fn f<S: Scalar>(&self, x: &SVector<S, 4>, u: &SVector<S, 2>) -> SVector<S, 4> {
        SVector::from([
            x[3] * x[2].cos(),
            x[3] * x[2].sin(),
            x[3] * u[1].tan() / self.wheelbase,
            u[0],
        ])
    }

    /// The point ahead and the speed: `ocp.q` weighs these three.
    fn output<S: Scalar>(&self, x: &SVector<S, 4>) -> SVector<S, 3> {
        let p = self.ahead(x);
        SVector::from([p[0], p[1], x[3]])
    }

    /// At rest, heading along x, the point ahead on the set point r.
    fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, 4> {
        SVector::from([r[0] - self.la, r[1], 0.0, 0.0])
    }

    /// The point the record and the figures draw: (p_x, ṗ_x, p_y, ṗ_y).
    fn point(&self, x: &SVector<f64, 4>) -> Vector4<f64> {
        let p = self.ahead(x);
        let (s, c) = x[2].sin_cos();
        Vector4::new(p[0], x[3] * c, p[1], x[3] * s)
    }

    /// The fallback law u = κ(x, x_ref), since no LQR exists at rest: the
    /// point ahead is steered home at the velocity −(p − p_ref), which in
    /// the car's frame is a wanted speed (tracked by a) and a yaw rate
    /// (turned into a steering angle at the current speed). It runs on the
    /// fast thread when a plan is late, so it must not allocate.
    fn terminal_law(
        &self,
        x: &SVector<f64, 4>,
        x_ref: &SVector<f64, 4>,
    ) -> Option<SVector<f64, 2>> {
        let e = self.ahead(x) - self.ahead(x_ref);
        let (s, c) = x[2].sin_cos();
        let forward = -(c * e[0] + s * e[1]);
        let sideways = -(-s * e[0] + c * e[1]);
        let yaw_rate = sideways / self.la;
        // Below 0.1 m/s steering turns nothing: wheels straight.
        let delta = match x[3].abs() > 0.1 {
            true => (yaw_rate * self.wheelbase / x[3]).atan(),
            false => 0.0,
        };
        Some(SVector::from([
            2.0 * (forward - x[3]),
            delta.clamp(-STEERING_LIMIT, STEERING_LIMIT),
        ]))
    }
}

fn main() -> std::process::ExitCode {
    // rhcd's command line with this model known beside the built-in ones.
    rhcd::cli::main_with(Builtin.with::<KinematicCar, 4, 2, 3>())
}
