//! The pendulum on a cart of the acados examples (`pendulum_on_cart`).
//!
//! State (p, θ, v, ω) with θ = 0 upright, input the force F on the cart.
//! With M the cart's mass, m the pole's, l its length and g gravity,
//! D = M + m − m cos²θ and
//! p̈ = (−m l sinθ ω² + m g cosθ sinθ + F) / D,
//! θ̈ = (−m l cosθ sinθ ω² + F cosθ + (M + m) g sinθ) / (l D).

use super::spec::{ModelSpec, Parameter, Scalar, Var};
use nalgebra::{SVector, Vector2, Vector4};

/// The cart-pole with its parameters ([`Default`]: the acados example's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartPole {
    /// Cart mass M, kg.
    pub cart_mass: f64,
    /// Pole mass m, kg.
    pub pole_mass: f64,
    /// Pole length l, m.
    pub length: f64,
    /// Gravity g, m/s².
    pub gravity: f64,
}

const STATES: [Var; 4] = [
    Var::new("p", "m"),
    Var::new("theta", "rad"),
    Var::new("v", "m/s"),
    Var::new("omega", "rad/s"),
];

impl Default for CartPole {
    fn default() -> Self {
        Self {
            cart_mass: 1.0,
            pole_mass: 0.1,
            length: 0.8,
            gravity: 9.81,
        }
    }
}

impl ModelSpec<4, 1, 4> for CartPole {
    const KIND: &'static str = "cartpole";
    const SUMMARY: &'static str = "a pole on a cart pushed by a force F (theta = 0 upright): the swing-up of the acados examples";
    const STATES: [Var; 4] = STATES;
    const INPUTS: [Var; 1] = [Var::new("F", "N")];
    const OUTPUTS: [Var; 4] = STATES;
    const PARAMETERS: &'static [Parameter] = &[
        Parameter {
            name: "cart_mass",
            default: 1.0,
            unit: "kg",
            meaning: "mass M of the cart",
            range: (0.01, 1000.0),
        },
        Parameter {
            name: "pole_mass",
            default: 0.1,
            unit: "kg",
            meaning: "mass m of the pole",
            range: (0.001, 1000.0),
        },
        Parameter {
            name: "length",
            default: 0.8,
            unit: "m",
            meaning: "length l of the pole",
            range: (0.01, 100.0),
        },
        Parameter {
            name: "gravity",
            default: 9.81,
            unit: "m/s^2",
            meaning: "gravitational acceleration g",
            range: (0.1, 100.0),
        },
    ];
    const SETPOINT: &'static [Var] = &[Var::new("p", "m")];
    const ANGLES: &'static [usize] = &[1];
    const DISTURBED: &'static [usize] = &[2, 3];

    fn new(p: &[f64]) -> Result<Self, String> {
        if p.iter().any(|v| *v <= 0.0) {
            return Err("must be positive".into());
        }
        Ok(Self {
            cart_mass: p[0],
            pole_mass: p[1],
            length: p[2],
            gravity: p[3],
        })
    }

    fn f<S: Scalar>(&self, x: &SVector<S, 4>, u: &SVector<S, 1>) -> SVector<S, 4> {
        let (big_m, m, l, g) = (self.cart_mass, self.pole_mass, self.length, self.gravity);
        let (theta, v, omega, force) = (x[1], x[2], x[3], u[0]);
        let (s, c) = (theta.sin(), theta.cos());
        let d = (c * c * -m) + (big_m + m);
        let pdd = (s * omega * omega * (-m * l) + c * s * (m * g) + force) / d;
        let tdd = (c * s * omega * omega * (-m * l) + force * c + s * ((big_m + m) * g)) / (d * l);
        SVector::from([v, omega, pdd, tdd])
    }

    fn output<S: Scalar>(&self, x: &SVector<S, 4>) -> SVector<S, 4> {
        *x
    }

    fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, 4> {
        SVector::from([r[0], 0.0, 0.0, 0.0])
    }

    fn point(&self, x: &SVector<f64, 4>) -> Vector4<f64> {
        Vector4::new(x[0], x[2], 0.0, 0.0)
    }
}
