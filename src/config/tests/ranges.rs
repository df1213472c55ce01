//! Each declared range is what validation enforces: a value at its edge is
//! accepted, one just outside is refused with an error naming the key.

use super::super::catalogue;
use super::super::keys::Range;
use super::samples::{self, dotted, set};
use super::*;
use crate::config::limits::MAX_TICK;
use toml::{Table, Value};

/// Values on either side of `range`'s edges, each with whether it is
/// accepted, for a key of tick period `tick`.
fn probes(range: Range, integer: bool, tick: f64) -> Vec<(f64, bool)> {
    let below = |v: f64| if integer { v - 1.0 } else { v.next_down() };
    let above = |v: f64| if integer { v + 1.0 } else { v.next_up() };
    let edges = |lo: f64, hi: f64| {
        vec![
            (lo, true),
            (hi, true),
            (below(lo), false),
            (above(hi), false),
        ]
    };
    match range {
        Range::Any | Range::OneOf(_) => vec![],
        Range::Finite => vec![(1.0, true), (f64::INFINITY, false), (f64::NAN, false)],
        Range::Positive(_) => vec![(0.0, false), (-1.0, false), (f64::INFINITY, false)],
        Range::Seconds(max, _) => vec![
            (0.0, false),
            (-1.0, false),
            (f64::INFINITY, false),
            (max, true),
            (above(max), false),
        ],
        Range::NonNegative(_) => vec![(0.0, true), (below(0.0), false), (f64::INFINITY, false)],
        Range::Between(lo, hi, _) => edges(lo, hi),
        Range::Ticks(min, max) => edges(min * tick, max),
        Range::Probability => edges(0.0, 1.0),
        Range::Priority => edges(0.0, 99.0),
        Range::BelowTick => vec![
            (0.0, true),
            (999.0, true),
            (tick * 1e6, false),
            (below(0.0), false),
        ],
    }
}

/// The unit a refusal of `range` must name, if it has one.
fn unit(range: Range) -> Option<&'static str> {
    match range {
        Range::Seconds(..) | Range::Ticks(..) => Some(" s"),
        Range::BelowTick => Some(" µs"),
        Range::Between(_, _, u) | Range::Positive(u) | Range::NonNegative(u) if !u.is_empty() => {
            Some(u.trim_start_matches(" of"))
        }
        _ => None,
    }
}

/// `doc` as `Config::parse` takes it.
fn validated(doc: &Table) -> Result<Config, ConfigError> {
    parse(&toml::to_string(doc).unwrap())
}

/// The document in which `key` is probed: the first whose kinds have it.
/// The tick's upper edge needs a grid step, safe-state times and a link
/// timeout of at least that tick. `[ros2]` is read only for a robot on ROS 2,
/// where `[link]` is not: a `ros2` key is probed with the plant as its robot.
fn context(key: &str) -> Table {
    let mut doc = samples::variants()
        .into_iter()
        .map(|v| v.doc)
        .find(|doc| dotted(doc).contains_key(key))
        .unwrap_or_else(|| panic!("no document has {key}"));
    if key.starts_with("ros2.") {
        let robot = doc.remove("plant").expect("a plant");
        let mut plant = Table::new();
        plant.insert("kind".into(), Value::String("ros2".into()));
        plant.insert("robot".into(), robot);
        doc.insert("plant".into(), Value::Table(plant));
        doc.remove("link");
    } else {
        doc.remove("ros2");
    }
    if key == "ocp.step" {
        // The step's upper edge needs a horizon and a sampling period that
        // are whole multiples of it.
        let max = crate::config::limits::MAX_GRID_STEP;
        set(&mut doc, "ocp.horizon", Value::Float(2.0 * max));
        set(&mut doc, "control.sampling_period", Value::Float(max));
    }
    if key == "ocp.terminal.p" || key.starts_with("control.state_") {
        // A P as written is a named model's, and state bounds are probed on
        // one: the cart-pole's, 4×4 and of 4 states like the samples.
        let mut plant = Table::new();
        plant.insert("kind".into(), Value::String("cartpole".into()));
        plant.insert("initial_state".into(), Value::try_from([0.0; 4]).unwrap());
        set(&mut doc, "model.kind", Value::String("cartpole".into()));
        doc.insert("plant".into(), Value::Table(plant));
        set(&mut doc, "ocp.r", Value::try_from([1.0]).unwrap());
        set(
            &mut doc,
            "control.input_min",
            Value::try_from([-10.0]).unwrap(),
        );
        set(
            &mut doc,
            "control.input_max",
            Value::try_from([10.0]).unwrap(),
        );
        set(
            &mut doc,
            "reference.waypoints",
            Value::try_from([[1.0], [3.0]]).unwrap(),
        );
    }
    let named = dotted(&doc).get("model.kind").and_then(Value::as_str) == Some("cartpole");
    if !named {
        // The samples' state bounds are sized for the cart-pole they are
        // probed on, not for the unicycle's five states.
        if let Some(Value::Table(control)) = doc.get_mut("control") {
            for k in ["state_min", "state_max", "state_weight", "state_margin"] {
                control.remove(k);
            }
        }
    }
    // No built-in model declares constraints, so none takes their weights
    // (a registered model's are tested with it).
    if let Some(Value::Table(control)) = doc.get_mut("control") {
        for k in ["constraint_weight", "terminal_constraint_weight"] {
            control.remove(k);
        }
    }
    // A trajectory is the whole reference, not with the waypoints the
    // others are probed with; its file is tested on its own.
    if let Some(Value::Table(reference)) = doc.get_mut("reference") {
        reference.remove("trajectory");
        reference.remove("loop");
    }
    if key == "control.tick" {
        for k in [
            "ocp.step",
            "safety.max_sample_age",
            "safety.recovery",
            "link.timeout",
        ] {
            set(&mut doc, k, Value::Float(MAX_TICK));
        }
    }
    // A declared state rate bounds `safety.max_sample_age` from below (one
    // period, checked on its own): each is probed with the other left out.
    // The robot's rate is declared on `[plant]` (or `[ros2]`) alone.
    if let Some(Value::Table(p)) = doc.get_mut("plant")
        && let Some(Value::Table(robot)) = p.get_mut("robot")
    {
        robot.remove("state_rate");
    }
    let mut leave_out = |section: &str, leaf: &str| {
        if let Some(Value::Table(t)) = doc.get_mut(section) {
            t.remove(leaf);
        }
    };
    if key.ends_with(".state_rate") {
        leave_out("safety", "max_sample_age");
    }
    if key == "safety.max_sample_age" {
        leave_out("plant", "state_rate");
        leave_out("ros2", "state_rate");
    }
    doc
}

#[test]
fn validation_enforces_each_declared_range() {
    let mut probed = 0;
    for key in catalogue::all() {
        let name = key.name();
        let doc = context(name);
        if let Err(e) = validated(&doc) {
            panic!("the document for {name} is refused: {e}");
        }
        let tick = dotted(&doc)["control.tick"].as_float().unwrap();
        for (v, accepted) in probes(key.range(), key.integer(), tick) {
            let mut doc = doc.clone();
            let value = if key.integer() {
                Value::Integer(v as i64)
            } else {
                Value::Float(v)
            };
            set(&mut doc, name, value);
            match validated(&doc) {
                Ok(_) if accepted => {}
                Err(e) if !accepted => {
                    let e = e.to_string();
                    assert!(e.starts_with(&format!("{name} = ")), "{name} = {v}: {e}");
                    if let Some(unit) = unit(key.range()) {
                        assert!(e.contains(unit), "{name} = {v}: {e} lacks {unit:?}");
                    }
                }
                Ok(_) => panic!("{name} = {v} is accepted, outside {:?}", key.range()),
                Err(e) => panic!("{name} = {v} is refused, inside {:?}: {e}", key.range()),
            }
            probed += 1;
        }
    }
    // Every range but Any was probed.
    assert!(probed > 100, "{probed}");
}
