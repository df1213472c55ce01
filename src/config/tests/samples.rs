//! Full documents of every kind, built from the key declarations: every
//! declared key is written (with its default, or a sample value when it has
//! none), and which keys each `kind` accepts is found by asking serde.

use super::super::RawEstimator;
use super::super::raw::{RawConfig, RawDisturbance, RawModel, RawPlant, RawTerminal};
use super::super::{ConfigError, catalogue, keys, kinds, parse};
use toml::{Table, Value};

/// A valid value for every key that has no default.
const SAMPLES: &[(&str, &str)] = &[
    ("plant.kind", "\"unicycle\""),
    (
        "plant.robot",
        "{ kind = \"double_integrator\", initial_state = [0.0, 0.0, 0.0, 0.0], substeps = 1 }",
    ),
    ("plant.initial_state", "[6.0, 2.0, 5.0, -4.0]"),
    ("plant.state_rate", "50.0"),
    ("plant.mass", "4.0"),
    ("plant.inertia", "0.08"),
    ("plant.la", "0.25"),
    ("plant.theta0", "0.3"),
    ("disturbance.accel", "[0.1, -0.1]"),
    ("disturbance.frequency", "0.5"),
    ("disturbance.std", "0.2"),
    ("disturbance.hold", "0.1"),
    ("ocp.horizon", "5.0"),
    ("ocp.step", "0.05"),
    ("ocp.q", "[1.0, 1.0, 1.0, 1.0]"),
    ("ocp.r", "[1.0, 1.0]"),
    ("ocp.terminal.kind", "\"chen_allgower\""),
    ("ocp.terminal.kappa", "0.866"),
    ("ocp.terminal.p", "[1.0, 1.0, 1.0, 1.0]"),
    ("control.strategy", "\"modified\""),
    ("control.sampling_period", "0.5"),
    ("control.input_min", "[-10.0, -10.0]"),
    ("control.input_max", "[10.0, 10.0]"),
    ("control.state_min", "[-10.0, -inf, -inf, -inf]"),
    ("control.state_max", "[10.0, inf, inf, inf]"),
    ("control.state_weight", "[100.0, inf, inf, inf]"),
    ("control.state_margin", "[0.5, 0.0, 0.0, 0.0]"),
    ("control.constraint_weight", "[10.0]"),
    ("control.terminal_constraint_weight", "[10.0]"),
    ("reference.waypoints", "[[1.0, 2.0], [3.0, 4.0]]"),
    ("reference.dwell", "2.0"),
    ("reference.trajectory", "\"figure_eight.csv\""),
    ("safety.max_sample_age", "0.05"),
    ("link.timeout", "0.03"),
    ("service.control_socket", "\"/tmp/rhcd-test.sock\""),
    ("link.key_file", "\"/etc/rhcd/link.key\""),
    ("ros2.domain_id", "7"),
    ("ros2.state_rate", "50.0"),
    ("ros2.state_type", "\"sensor_msgs/JointState\""),
    ("ros2.state_joints", "[\"cart\", \"pole\"]"),
    ("ros2.command_type", "\"std_msgs/Float64MultiArray\""),
];

/// The tables whose keys depend on their `kind`, with the kinds' names.
pub(super) fn kinded() -> [(&'static str, &'static [&'static str]); 5] {
    [
        ("model", kinds::names::<RawModel>()),
        ("plant", kinds::names::<RawPlant>()),
        ("disturbance", kinds::names::<RawDisturbance>()),
        ("estimator", kinds::names::<RawEstimator>()),
        ("ocp.terminal", kinds::names::<RawTerminal>()),
    ]
}

/// The value a full document writes for `key`.
fn sample(key: &dyn keys::Declared) -> Value {
    if let Some((_, text)) = SAMPLES.iter().find(|(k, _)| *k == key.name()) {
        let table: Table = format!("v = {text}").parse().expect("a sample parses");
        return table["v"].clone();
    }
    match key.fill() {
        keys::Fill::Value(_, v) => v,
        other => panic!("{}: no sample value for {other:?}", key.name()),
    }
}

/// `v` at the dotted `key` of `doc`, creating the tables on the way.
pub(super) fn set(doc: &mut Table, key: &str, v: Value) {
    let (path, leaf) = key.rsplit_once('.').expect("a dotted key");
    let mut table = doc;
    for part in path.split('.') {
        table = table
            .entry(part)
            .or_insert_with(|| Value::Table(Table::new()))
            .as_table_mut()
            .expect("a table");
    }
    table.insert(leaf.into(), v);
}

/// Removes the dotted `key` (a key or a table) of `doc`.
pub(super) fn remove(doc: &mut Table, key: &str) {
    let mut table = doc;
    let mut parts: Vec<&str> = key.split('.').collect();
    let leaf = parts.pop().expect("a key");
    for part in parts {
        table = table[part].as_table_mut().expect("a table");
    }
    table.remove(leaf);
}

/// A document's keys, dotted (lists are values, and so is `plant.robot`).
pub(super) fn dotted(doc: &Table) -> Table {
    fn walk(prefix: &str, t: &Table, out: &mut Table) {
        for (k, v) in t {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                Value::Table(inner) if key != "plant.robot" => walk(&key, inner, out),
                v => {
                    out.insert(key, v.clone());
                }
            }
        }
    }
    let mut out = Table::new();
    walk("", doc, &mut out);
    out
}

/// The file's keys as serde filled them in, dotted.
pub(super) fn filled(raw: &RawConfig) -> Table {
    match Value::try_from(raw).expect("a raw config serializes") {
        Value::Table(t) => dotted(&t),
        _ => panic!("a raw config serializes to a table"),
    }
}

/// Parses `doc` into the raw structs.
pub(super) fn raw(doc: &Table) -> Result<RawConfig, ConfigError> {
    parse::parse(
        &toml::to_string(doc).expect("a document serializes"),
        "test.toml",
    )
}

/// The field serde called unknown in `err`, if that is what it says.
fn unknown_field(err: &ConfigError) -> Option<(String, String)> {
    let ConfigError::Parse { location, message } = err else {
        return None;
    };
    let field = message.strip_prefix("unknown field `")?.split_once('`')?.0;
    let path = location.rsplit_once(": ")?.1;
    Some((path.to_string(), field.to_string()))
}

/// One document: the keys its kinds accept, all written.
pub(super) struct Variant {
    /// The table whose kind this variant chose (or "" for the base).
    pub table: &'static str,
    /// That kind.
    pub kind: &'static str,
    /// The document.
    pub doc: Table,
}

/// `doc` without the keys serde refuses as unknown.
fn reduced(mut doc: Table) -> Table {
    for _ in 0..100 {
        match raw(&doc) {
            Ok(_) => return doc,
            Err(e) => {
                let (path, field) = unknown_field(&e).unwrap_or_else(|| panic!("{e}"));
                remove(&mut doc, &format!("{path}.{field}"));
            }
        }
    }
    panic!("no document of these kinds parses")
}

/// Every declared key written, each kinded table with its base kind.
fn full() -> Table {
    let mut doc = Table::new();
    for key in catalogue::all() {
        set(&mut doc, key.name(), sample(key));
    }
    doc
}

/// The base document and one per kind of every kinded table.
pub(super) fn variants() -> Vec<Variant> {
    let mut out = vec![Variant {
        table: "",
        kind: "",
        doc: reduced(full()),
    }];
    for (table, names) in kinded() {
        for &kind in names {
            let mut doc = full();
            set(
                &mut doc,
                &format!("{table}.kind"),
                Value::String(kind.into()),
            );
            out.push(Variant {
                table,
                kind,
                doc: reduced(doc),
            });
        }
    }
    out
}
