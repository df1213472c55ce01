//! The kinematic unicycle: a mobile base that takes velocity commands (a
//! ROS Twist), ẋ = v cosθ, ẏ = v sinθ, θ̇ = ω, regulated at the point L_a
//! ahead of its axle, p = (x + L_a cosθ, y + L_a sinθ).
//!
//! Its linearization at rest cannot move sideways, so no LQR stabilizes it;
//! the point ahead, though, has ṗ = Rot(θ)[v, L_a ω]ᵀ, which is invertible
//! for L_a ≠ 0: the terminal law is u = Rot(θ)-inverse of −k (p − p_ref),
//! and the terminal cost is a matrix on the point (`ocp.terminal.kind =
//! "matrix"`).

use super::spec::{ModelSpec, Parameter, Scalar, Var};
use nalgebra::{SVector, Vector2, Vector4};

/// The kinematic unicycle with its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicUnicycle {
    /// Distance L_a of the regulated point ahead of the axle, m.
    pub la: f64,
    /// Gain k of the terminal law, 1/s.
    pub law_gain: f64,
}

impl KinematicUnicycle {
    fn ahead<S: Scalar>(&self, x: &SVector<S, 3>) -> SVector<S, 2> {
        SVector::from([x[0] + x[2].cos() * self.la, x[1] + x[2].sin() * self.la])
    }
}

impl ModelSpec<3, 2, 2> for KinematicUnicycle {
    const KIND: &'static str = "kinematic_unicycle";
    const SUMMARY: &'static str =
        "a mobile base commanded by velocities (v, omega), as a ROS Twist drives one";
    const STATES: [Var; 3] = [
        Var::new("x", "m"),
        Var::new("y", "m"),
        Var::new("theta", "rad"),
    ];
    const INPUTS: [Var; 2] = [Var::new("v", "m/s"), Var::new("omega", "rad/s")];
    const OUTPUTS: [Var; 2] = [Var::new("p_x", "m"), Var::new("p_y", "m")];
    const PARAMETERS: &'static [Parameter] = &[
        Parameter {
            name: "la",
            default: 0.25,
            unit: "m",
            meaning: "distance of the regulated point ahead of the axle",
            range: (0.01, 10.0),
        },
        Parameter {
            name: "law_gain",
            default: 1.0,
            unit: "1/s",
            meaning: "gain k of the terminal law on the point ahead",
            range: (0.01, 100.0),
        },
    ];
    const SETPOINT: &'static [Var] = &[Var::new("p_x", "m"), Var::new("p_y", "m")];
    const ANGLES: &'static [usize] = &[2];
    const DISTURBED: &'static [usize] = &[0, 1];
    // Its law's turns are not always the cheapest way round (see
    // `ModelSpec::BOTH_COLD_STARTS`).
    const BOTH_COLD_STARTS: bool = true;

    fn new(p: &[f64]) -> Result<Self, String> {
        if p.iter().any(|v| *v <= 0.0) {
            return Err("must be positive".into());
        }
        Ok(Self {
            la: p[0],
            law_gain: p[1],
        })
    }

    fn f<S: Scalar>(&self, x: &SVector<S, 3>, u: &SVector<S, 2>) -> SVector<S, 3> {
        SVector::from([u[0] * x[2].cos(), u[0] * x[2].sin(), u[1]])
    }

    fn output<S: Scalar>(&self, x: &SVector<S, 3>) -> SVector<S, 2> {
        self.ahead(x)
    }

    /// Heading 0, the axle L_a behind the set point.
    fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, 3> {
        SVector::from([r[0] - self.la, r[1], 0.0])
    }

    /// The point's velocity is not a state (it is the input's): 0.
    fn point(&self, x: &SVector<f64, 3>) -> Vector4<f64> {
        let p = self.ahead(x);
        Vector4::new(p[0], 0.0, p[1], 0.0)
    }

    fn terminal_law(
        &self,
        x: &SVector<f64, 3>,
        x_ref: &SVector<f64, 3>,
    ) -> Option<SVector<f64, 2>> {
        let e = self.ahead(x) - self.ahead(x_ref);
        let a = -self.law_gain * e;
        let (s, c) = x[2].sin_cos();
        Some(SVector::from([
            c * a[0] + s * a[1],
            (-s * a[0] + c * a[1]) / self.la,
        ]))
    }
}
