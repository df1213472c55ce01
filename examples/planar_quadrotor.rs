//! Your own model, without forking rhcd: a planar quadrotor (a drone seen
//! from the side, two rotors), written once over a generic scalar. rhcd
//! differentiates it, designs its terminal cost and fallback law from its
//! linearization at hover, and runs every command on it:
//!
//!     cargo run --release --example planar_quadrotor -- \
//!         simulate --config examples/planar_quadrotor.toml

use rhcd::assemble::{Builtin, Models};
use rhcd::model::{ModelSpec, Parameter, Scalar, Var};
use rhcd::nalgebra::{SVector, Vector2, Vector4};

/// Mass m, inertia J, arm length l, gravity g.
#[derive(Clone, Copy, Debug)]
struct PlanarQuadrotor {
    mass: f64,
    inertia: f64,
    arm: f64,
    gravity: f64,
}

/// How far each rotor is below the floor: g ≤ 0 keeps it above.
const ROTORS_BELOW_FLOOR: [Var; 2] = [
    Var::new("left_rotor_depth", "m"),
    Var::new("right_rotor_depth", "m"),
];

const STATES: [Var; 6] = [
    Var::new("x", "m"),
    Var::new("y", "m"),
    Var::new("phi", "rad"),
    Var::new("vx", "m/s"),
    Var::new("vy", "m/s"),
    Var::new("omega", "rad/s"),
];

impl ModelSpec<6, 2, 6> for PlanarQuadrotor {
    const KIND: &'static str = "planar_quadrotor";
    const SUMMARY: &'static str = "a drone in the vertical plane, two rotor thrusts";
    const STATES: [Var; 6] = STATES;
    const INPUTS: [Var; 2] = [Var::new("thrust_left", "N"), Var::new("thrust_right", "N")];
    const OUTPUTS: [Var; 6] = STATES;
    const PARAMETERS: &'static [Parameter] = &[
        Parameter {
            name: "mass",
            default: 1.0,
            unit: "kg",
            meaning: "mass m",
            range: (0.01, 100.0),
        },
        Parameter {
            name: "inertia",
            default: 0.02,
            unit: "kg m^2",
            meaning: "moment of inertia J",
            range: (1e-5, 100.0),
        },
        Parameter {
            name: "arm",
            default: 0.2,
            unit: "m",
            meaning: "rotor arm l",
            range: (0.01, 10.0),
        },
        Parameter {
            name: "gravity",
            default: 9.81,
            unit: "m/s^2",
            meaning: "gravity g",
            range: (0.1, 100.0),
        },
    ];
    const SETPOINT: &'static [Var] = &[Var::new("x", "m"), Var::new("y", "m")];
    /// Its tilt phi is an angle: a drone flipped a whole turn is level.
    const ANGLES: &'static [usize] = &[2];
    /// Wind pushes on the horizontal and vertical velocities.
    const DISTURBED: &'static [usize] = &[3, 4];
    /// Both rotors stay above the floor y = 0, on the path and at its end.
    const CONSTRAINTS: &'static [Var] = &ROTORS_BELOW_FLOOR;
    const TERMINAL_CONSTRAINTS: &'static [Var] = &ROTORS_BELOW_FLOOR;

    fn new(p: &[f64]) -> Result<Self, String> {
        if p.iter().any(|v| *v <= 0.0) {
            return Err("must be positive".into());
        }
        Ok(Self {
            mass: p[0],
            inertia: p[1],
            arm: p[2],
            gravity: p[3],
        })
    }

    /// ẍ = −(u₁ + u₂) sin φ / m, ÿ = (u₁ + u₂) cos φ / m − g, φ̈ = l (u₂ − u₁) / J.
    fn f<S: Scalar>(&self, x: &SVector<S, 6>, u: &SVector<S, 2>) -> SVector<S, 6> {
        let thrust = u[0] + u[1];
        let phi = x[2];
        SVector::from([
            x[3],
            x[4],
            x[5],
            -thrust * phi.sin() / self.mass,
            thrust * phi.cos() / self.mass - self.gravity,
            (u[1] - u[0]) * (self.arm / self.inertia),
        ])
    }

    fn output<S: Scalar>(&self, x: &SVector<S, 6>) -> SVector<S, 6> {
        *x
    }

    /// Hovering level at the set point.
    fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, 6> {
        SVector::from([r[0], r[1], 0.0, 0.0, 0.0, 0.0])
    }

    /// Each rotor carries half the weight.
    fn equilibrium_input(&self, _: &SVector<f64, 6>) -> SVector<f64, 2> {
        SVector::repeat(self.mass * self.gravity / 2.0)
    }

    fn point(&self, x: &SVector<f64, 6>) -> Vector4<f64> {
        Vector4::new(x[0], x[3], x[1], x[4])
    }

    /// The rotors sit at y ∓ l sin φ: each one's depth below the floor.
    fn constraints<S: Scalar>(&self, x: &SVector<S, 6>, _u: &SVector<S, 2>, g: &mut [S]) {
        self.terminal_constraints(x, g);
    }

    fn terminal_constraints<S: Scalar>(&self, x: &SVector<S, 6>, g: &mut [S]) {
        let lift = x[2].sin() * self.arm;
        g[0] = -(x[1] - lift);
        g[1] = -(x[1] + lift);
    }
}

fn main() -> std::process::ExitCode {
    rhcd::cli::main_with(Builtin.with::<PlanarQuadrotor, 6, 2, 6>())
}
