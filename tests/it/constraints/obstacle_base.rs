//! A model of the kind a user writes: the kinematic unicycle with a disc
//! obstacle its base must stay out of, declared as a path and a terminal
//! constraint g = r² − ‖(x, y) − c‖² ≤ 0 beside its vector field.

use nalgebra::{SVector, Vector2, Vector4};
use rhcd::assemble::{Builtin, Models};
use rhcd::model::{KinematicUnicycle, ModelSpec, Parameter, Scalar, Var};

/// The base and its obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleBase {
    pub base: KinematicUnicycle,
    pub centre: Vector2<f64>,
    pub radius: f64,
}

impl ObstacleBase {
    fn clearance<S: Scalar>(&self, x: &SVector<S, 3>) -> S {
        let (dx, dy) = (
            x[0] - S::from(self.centre[0]),
            x[1] - S::from(self.centre[1]),
        );
        S::from(self.radius * self.radius) - dx * dx - dy * dy
    }
}

type Base = KinematicUnicycle;

impl ModelSpec<3, 2, 2> for ObstacleBase {
    const KIND: &'static str = "obstacle_base";
    const SUMMARY: &'static str = "a mobile base kept out of a disc";
    const STATES: [Var; 3] = <Base as ModelSpec<3, 2, 2>>::STATES;
    const INPUTS: [Var; 2] = <Base as ModelSpec<3, 2, 2>>::INPUTS;
    const OUTPUTS: [Var; 2] = <Base as ModelSpec<3, 2, 2>>::OUTPUTS;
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
            meaning: "gain of the terminal law",
            range: (0.01, 100.0),
        },
        Parameter {
            name: "cx",
            default: -1.0,
            unit: "m",
            meaning: "the obstacle's centre, x",
            range: (-1000.0, 1000.0),
        },
        Parameter {
            name: "cy",
            default: 1.08,
            unit: "m",
            meaning: "the obstacle's centre, y",
            range: (-1000.0, 1000.0),
        },
        Parameter {
            name: "r",
            default: 0.3,
            unit: "m",
            meaning: "the obstacle's radius",
            range: (0.01, 100.0),
        },
    ];
    const SETPOINT: &'static [Var] = <Base as ModelSpec<3, 2, 2>>::SETPOINT;
    const DISTURBED: &'static [usize] = <Base as ModelSpec<3, 2, 2>>::DISTURBED;
    const BOTH_COLD_STARTS: bool = <Base as ModelSpec<3, 2, 2>>::BOTH_COLD_STARTS;
    const CONSTRAINTS: &'static [Var] = &[Var::new("obstacle", "m^2")];
    const TERMINAL_CONSTRAINTS: &'static [Var] = &[Var::new("obstacle", "m^2")];

    fn new(p: &[f64]) -> Result<Self, String> {
        if p[4] <= 0.0 {
            return Err("the radius must be positive".into());
        }
        Ok(Self {
            base: <Base as ModelSpec<3, 2, 2>>::new(&p[..2])?,
            centre: Vector2::new(p[2], p[3]),
            radius: p[4],
        })
    }
    fn f<S: Scalar>(&self, x: &SVector<S, 3>, u: &SVector<S, 2>) -> SVector<S, 3> {
        self.base.f(x, u)
    }
    fn output<S: Scalar>(&self, x: &SVector<S, 3>) -> SVector<S, 2> {
        self.base.output(x)
    }
    fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, 3> {
        self.base.equilibrium(r)
    }
    fn point(&self, x: &SVector<f64, 3>) -> Vector4<f64> {
        self.base.point(x)
    }
    fn terminal_law(&self, x: &SVector<f64, 3>, r: &SVector<f64, 3>) -> Option<SVector<f64, 2>> {
        self.base.terminal_law(x, r)
    }
    fn constraints<S: Scalar>(&self, x: &SVector<S, 3>, _u: &SVector<S, 2>, g: &mut [S]) {
        g[0] = self.clearance(x);
    }
    fn terminal_constraints<S: Scalar>(&self, x: &SVector<S, 3>, g: &mut [S]) {
        g[0] = self.clearance(x);
    }
}

/// rhcd's built-in models and this one, made known to the config.
pub fn models() -> impl Models {
    let models = Builtin.with::<ObstacleBase, 3, 2, 2>();
    models.register();
    models
}
