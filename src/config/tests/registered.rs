//! Every model known by name, built in or registered by a program before
//! it hands over to rhcd, is read like the paper's kinds: its keys are
//! exactly those its description declares, with their declared defaults.

use super::named::spec;
use super::samples::{filled, raw, remove, set};
use super::*;
use crate::model::registry::{self, Info};
use crate::model::spec::{ModelSpec, Parameter, Scalar, Var};
use nalgebra::{SVector, Vector2, Vector4};
use std::collections::BTreeSet;
use toml::{Table, Value};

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
        range: (-1e6, 1e6),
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

/// MINIMAL with `[model]` and `[plant]` of `info`, every key written: each
/// model parameter at its default + 1, each plant one at its default + 2.
fn written(info: &dyn crate::model::ModelInfo) -> Table {
    let mut doc: Table = MINIMAL.parse().unwrap();
    let kind = Value::String(info.kind().into());
    let states = vec![Value::Float(0.0); info.states().len()];
    set(&mut doc, "model.kind", kind.clone());
    set(&mut doc, "plant.kind", kind);
    set(&mut doc, "plant.initial_state", Value::Array(states));
    set(&mut doc, "plant.substeps", Value::Integer(2));
    for p in info.parameters() {
        set(
            &mut doc,
            &format!("model.{}", p.name),
            Value::Float(p.default + 1.0),
        );
        set(
            &mut doc,
            &format!("plant.{}", p.name),
            Value::Float(p.default + 2.0),
        );
    }
    doc
}

#[test]
fn a_named_models_keys_are_its_declared_ones_with_their_defaults() {
    registry::register(&INTEGRATOR);
    for info in registry::all() {
        let doc = written(info);
        let keys = filled(&raw(&doc).unwrap());
        let params = info.parameters().iter().map(|p| p.name);
        let mut expected: BTreeSet<String> = [
            "model.kind",
            "plant.kind",
            "plant.initial_state",
            "plant.substeps",
        ]
        .map(String::from)
        .into();
        expected.extend(
            params
                .clone()
                .flat_map(|p| [format!("model.{p}"), format!("plant.{p}")]),
        );
        let accepted: BTreeSet<String> = keys
            .keys()
            .filter(|k| k.starts_with("model.") || k.starts_with("plant."))
            .cloned()
            .collect();
        assert_eq!(accepted, expected, "{}", info.kind());
        for p in info.parameters() {
            let (m, pl) = (format!("model.{}", p.name), format!("plant.{}", p.name));
            assert_eq!(keys[&m], Value::Float(p.default + 1.0), "{m}");
            assert_eq!(keys[&pl], Value::Float(p.default + 2.0), "{pl}");
            // Left out, the model's is its declared default and the plant's
            // is not written (it is [model]'s, which validation resolves).
            let mut doc = doc.clone();
            remove(&mut doc, &m);
            remove(&mut doc, &pl);
            let keys = filled(&raw(&doc).unwrap());
            assert_eq!(keys[&m], Value::Float(p.default), "{m}");
            assert_eq!(keys.get(&pl), None, "{pl}");
        }
        let mut without = doc.clone();
        remove(&mut without, "plant.substeps");
        let substeps = crate::config::keys::plant::SUBSTEPS.value();
        assert_eq!(
            filled(&raw(&without).unwrap())["plant.substeps"],
            Value::Integer(substeps.into())
        );
        remove(&mut without, "plant.initial_state");
        let e = raw(&without).unwrap_err().to_string();
        assert!(e.contains("missing field `initial_state`"), "{e}");
        for table in ["model", "plant"] {
            let mut doc = doc.clone();
            set(&mut doc, &format!("{table}.no_such_key"), Value::Float(1.0));
            let e = raw(&doc).unwrap_err().to_string();
            assert!(
                e.contains("unknown field `no_such_key`") && e.contains(table),
                "{e}"
            );
        }
    }
}
