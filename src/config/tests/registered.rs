//! A model a program registers before it hands over to rhcd is accepted
//! like a built-in one, its keys, sizes and names taken from its description.

use super::named::spec;
use super::*;
use crate::model::registry::{self, Info};
use crate::model::spec::{ModelSpec, Parameter, Scalar, Var};
use nalgebra::{SVector, Vector2, Vector4};

/// ẋ = k u: the smallest model a program could register.
#[derive(Clone, Debug)]
struct Integrator {
    gain: f64,
}

impl ModelSpec<1, 1, 1> for Integrator {
    const KIND: &'static str = "test_integrator";
    const SUMMARY: &'static str = "a point driven by its velocity";
    const STATES: [Var; 1] = [Var::new("q", "m")];
    const INPUTS: [Var; 1] = [Var::new("u", "m/s")];
    const OUTPUTS: [Var; 1] = [Var::new("q", "m")];
    const PARAMETERS: &'static [Parameter] = &[Parameter {
        name: "gain",
        default: 1.0,
        unit: "1",
        meaning: "gain k of the input",
    }];
    const SETPOINT: &'static [Var] = &[Var::new("q", "m")];
    const DISTURBED: &'static [usize] = &[0];

    fn new(p: &[f64]) -> Result<Self, String> {
        if p[0] == 0.0 {
            return Err("must not be zero".into());
        }
        Ok(Self { gain: p[0] })
    }
    fn f<S: Scalar>(&self, _x: &SVector<S, 1>, u: &SVector<S, 1>) -> SVector<S, 1> {
        SVector::from([u[0] * S::from(self.gain)])
    }
    fn output<S: Scalar>(&self, x: &SVector<S, 1>) -> SVector<S, 1> {
        *x
    }
    fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, 1> {
        SVector::from([r[0]])
    }
    fn point(&self, x: &SVector<f64, 1>) -> Vector4<f64> {
        Vector4::new(x[0], 0.0, 0.0, 0.0)
    }
}

static INTEGRATOR: Info<Integrator, 1, 1, 1> = Info::new();

#[test]
fn a_kind_registered_at_run_time_is_accepted() {
    registry::register(&INTEGRATOR);
    let text = r#"
[model]
kind = "test_integrator"
gain = 2.0
[plant]
kind = "test_integrator"
initial_state = [1.0]
[ocp]
horizon = 1.0
step = 0.1
q = [1.0]
r = [[0.5]]
[ocp.terminal]
kind = "lqr"
[control]
strategy = "modified"
sampling_period = 0.1
[reference]
waypoints = [[2.0]]
"#;
    let cfg = parse(text).unwrap();
    assert_eq!(cfg.reference.waypoints(), [Vector2::new(2.0, 0.0)]);
    let s = spec(cfg);
    assert_eq!(
        (s.info.kind(), s.model, s.plant),
        ("test_integrator", vec![2.0], vec![2.0])
    );
    assert_eq!(
        (s.initial_state, s.terminal),
        (vec![1.0], NamedTerminal::Lqr)
    );
    refused(
        parse(&text.replacen("gain = 2.0", "gain = 0.0", 1)),
        &["model.gain = 0", "must not be zero", "gain k of the input"],
    );
    // Now known, it is listed with the others.
    refused(
        parse(&text.replacen("kind = \"test_integrator\"", "kind = \"boat\"", 1)),
        &["model.kind = \"boat\"", "cartpole", "test_integrator"],
    );
}
