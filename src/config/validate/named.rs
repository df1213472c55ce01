//! A model known by name: its parameters, its plant, its weights and its
//! input bounds, each sized and named by the model's description
//! ([`crate::model::ModelInfo`]): a list has one number per state, input or
//! output, and an error names them.

use super::super::raw::{RawControl, RawNamedModel, RawNamedPlant, RawOcp, RawTerminal};
use super::super::{ConfigError, NamedSpec, NamedStateBounds, NamedTerminal, PlantKind, PlantSpec};
use super::check::{Bounds, finite, input_bounds, invalid, per_name};
use super::matrix::{positive_definite, positive_semi_definite, square};
use crate::config::keys::{ocp as ocp_keys, plant as plant_keys};
use crate::model::ModelInfo;
use nalgebra::Vector4;

/// The names of `vars`.
fn names(vars: &[crate::model::spec::Var]) -> Vec<&'static str> {
    vars.iter().map(|v| v.name).collect()
}

/// `values` (in the description's order, under `table`) when the model
/// takes them; else the error naming the parameter at fault when one alone
/// is (each tried with the others at their defaults), or the table.
fn accepted(table: &str, info: &dyn ModelInfo, values: &[f64]) -> Result<(), ConfigError> {
    let params = info.parameters();
    for (p, &v) in params.iter().zip(values) {
        finite(&format!("{table}.{}", p.name), v)?;
    }
    let Some(reason) = info.refuses(values) else {
        return Ok(());
    };
    let defaults: Vec<f64> = params.iter().map(|p| p.default).collect();
    let alone = |i: usize| {
        let mut v = defaults.clone();
        v[i] = values[i];
        info.refuses(&v).is_some()
    };
    let culprit = match info.refuses(&defaults) {
        None => (0..params.len()).find(|&i| alone(i)),
        Some(_) => None,
    };
    Err(match culprit {
        Some(i) => invalid(
            &format!("{table}.{}", params[i].name),
            values[i],
            format!("{reason} ({}, {})", params[i].meaning, params[i].unit),
        ),
        None => {
            let written: Vec<String> = params
                .iter()
                .zip(values)
                .map(|(p, v)| format!("{} = {v}", p.name))
                .collect();
            invalid(
                table,
                format!("{{ {} }}", written.join(", ")),
                format!(
                    "the {} model refuses these parameters: {reason}",
                    info.kind()
                ),
            )
        }
    })
}

/// `[model]`'s parameters, in the description's order (parsing filled in
/// the defaults).
pub(super) fn model(m: &RawNamedModel) -> Result<Vec<f64>, ConfigError> {
    let values: Vec<f64> = m
        .info
        .parameters()
        .iter()
        .map(|p| m.parameters.get(p.name).copied().unwrap_or(p.default))
        .collect();
    accepted("model", m.info, &values)?;
    Ok(values)
}

/// The plant of a named model, under `table` (`plant` or `plant.robot`):
/// its parameters (each `[model]`'s unless written), its state and the
/// [`PlantSpec`] that says it is the named one.
pub(super) fn plant(
    table: &str,
    p: &RawNamedPlant,
    model: &[f64],
    external: bool,
) -> Result<(Vec<f64>, Vec<f64>, PlantSpec), ConfigError> {
    let key = |k: &str| format!("{table}.{k}");
    let values: Vec<f64> = p
        .info
        .parameters()
        .iter()
        .zip(model)
        .map(|(param, &m)| p.parameters.get(param.name).copied().unwrap_or(m))
        .collect();
    accepted(table, p.info, &values)?;
    let x0 = per_name(
        &key("initial_state"),
        &p.initial_state,
        &names(&p.info.states()),
    )?;
    plant_keys::SUBSTEPS.check_as(&key("substeps"), p.substeps)?;
    let spec = PlantSpec {
        kind: PlantKind::Named,
        initial_state: Vector4::zeros(),
        substeps: p.substeps,
        external,
    };
    Ok((values, x0, spec))
}

/// `[ocp.terminal]` of a named model. One that brings its own terminal law
/// has a linearization no LQR stabilizes, so its P must be written.
fn terminal(
    t: &RawTerminal,
    info: &dyn ModelInfo,
    model: &[f64],
) -> Result<NamedTerminal, ConfigError> {
    let designed = |name: &str| {
        if info.has_own_law(model) {
            return Err(invalid(
                "ocp.terminal.kind",
                format!("{name:?}"),
                format!(
                    "{} brings its own terminal law: its linearization at the set point is not stabilizable, so no P can be designed from it; write P as kind = \"matrix\" with p",
                    info.kind()
                ),
            ));
        }
        Ok(())
    };
    Ok(match t {
        RawTerminal::ChenAllgower { kappa } => {
            designed("chen_allgower")?;
            NamedTerminal::ChenAllgower {
                kappa: ocp_keys::KAPPA.check(*kappa)?,
            }
        }
        RawTerminal::Care {} => designed("care").map(|_| NamedTerminal::Lqr)?,
        RawTerminal::Lqr {} => designed("lqr").map(|_| NamedTerminal::Lqr)?,
        RawTerminal::Matrix { p } => {
            let outputs = names(&info.outputs());
            let key = "ocp.terminal.p";
            let m = square(key, p, outputs.len(), Some(&outputs))?;
            NamedTerminal::Matrix(positive_semi_definite(key, p, m)?)
        }
    })
}

/// `control.input_min` and `control.input_max`: both or neither, one number
/// per input each, the lower below the upper. Whether they hold the set
/// point's input is for the model's equilibrium to say, when it is built.
fn bounds(c: &RawControl, inputs: &[&str]) -> Result<Option<Bounds>, ConfigError> {
    input_bounds(c, |key, v| per_name(key, v, inputs))
}

/// `control.state_min`, `state_max` and `state_weight`: one number per
/// state each, where ±∞ leaves a side free (a bound not given is free on
/// every state), the lower below the upper, each weight positive (∞, the
/// default: hard). A weight without bounds weighs nothing and is refused.
fn state_bounds(c: &RawControl, states: &[&str]) -> Result<Option<NamedStateBounds>, ConfigError> {
    let read = |key: &str, v: &Option<Vec<f64>>, absent: f64, what: &str| match v {
        None => Ok(vec![absent; states.len()]),
        Some(v) if v.len() != states.len() => Err(invalid(
            key,
            format!("{v:?}"),
            format!(
                "expected {} numbers ({}); {what}",
                states.len(),
                states.join(", ")
            ),
        )),
        Some(v) => match v.iter().position(|x| x.is_nan()) {
            Some(j) => Err(invalid(
                key,
                format!("{v:?}"),
                format!("{}'s entry is NaN, which bounds nothing; {what}", states[j]),
            )),
            None => Ok(v.clone()),
        },
    };
    if c.state_min.is_none() && c.state_max.is_none() {
        let given = [
            ("control.state_weight", "weighs", &c.state_weight),
            ("control.state_margin", "keeps inside", &c.state_margin),
        ];
        return match given.into_iter().find(|(_, _, v)| v.is_some()) {
            Some((key, does, Some(v))) => Err(invalid(
                key,
                format!("{v:?}"),
                format!(
                    "{does} state bounds, and none are given: add control.state_min or control.state_max"
                ),
            )),
            _ => Ok(None),
        };
    }
    let free = "inf or -inf leaves a side free";
    let lo = read("control.state_min", &c.state_min, f64::NEG_INFINITY, free)?;
    let hi = read("control.state_max", &c.state_max, f64::INFINITY, free)?;
    let (key, written) = match &c.state_max {
        Some(v) => ("control.state_max", v),
        None => (
            "control.state_min",
            c.state_min.as_ref().expect("one is given"),
        ),
    };
    let empty = |j: usize| lo[j] >= hi[j] || lo[j] == f64::INFINITY || hi[j] == f64::NEG_INFINITY;
    if let Some(j) = (0..states.len()).find(|&j| empty(j)) {
        return Err(invalid(
            key,
            format!("{written:?}"),
            format!(
                "leaves no room for {}: need state_min < state_max ({} against {}); to hold a state fixed, bound it tightly around its value",
                states[j], lo[j], hi[j]
            ),
        ));
    }
    let weighed = "a positive weight each, inf for a hard bound";
    let weight = read(
        "control.state_weight",
        &c.state_weight,
        f64::INFINITY,
        weighed,
    )?;
    if let Some(j) = weight.iter().position(|w| *w <= 0.0) {
        return Err(invalid(
            "control.state_weight",
            format!("{weight:?}"),
            format!(
                "{}'s weight must be positive (inf for a hard bound)",
                states[j]
            ),
        ));
    }
    let unbounded = |j: usize| lo[j] == f64::NEG_INFINITY && hi[j] == f64::INFINITY;
    if let Some(j) = (0..states.len()).find(|&j| weight[j].is_finite() && unbounded(j)) {
        return Err(invalid(
            "control.state_weight",
            format!("{weight:?}"),
            format!(
                "weighs {}, which has no bound: give it inf, or bound it in control.state_min or control.state_max",
                states[j]
            ),
        ));
    }
    let kept = "a margin ≥ 0 each, in the state's units";
    let margin = read("control.state_margin", &c.state_margin, 0.0, kept)?;
    let narrow = |j: usize| {
        !(margin[j] >= 0.0 && margin[j].is_finite()) || lo[j] + margin[j] >= hi[j] - margin[j]
    };
    if let Some(j) = (0..states.len()).find(|&j| narrow(j)) {
        return Err(invalid(
            "control.state_margin",
            format!("{margin:?}"),
            format!(
                "{}'s margin must be finite, ≥ 0 and leave room between its bounds ({} to {})",
                states[j], lo[j], hi[j]
            ),
        ));
    }
    Ok(Some(NamedStateBounds {
        lo,
        hi,
        weight,
        margin,
    }))
}

/// Everything of a named model but its plant's parameters and state.
pub(super) struct Problem {
    /// `ocp.q`.
    pub q: nalgebra::DMatrix<f64>,
    /// `ocp.r`.
    pub r: nalgebra::DMatrix<f64>,
    /// `[ocp.terminal]`.
    pub terminal: NamedTerminal,
    /// The input bounds.
    pub bounds: Option<Bounds>,
    /// The state bounds.
    pub state_bounds: Option<NamedStateBounds>,
}

/// Q (NY × NY, positive semi-definite: it may leave outputs unweighted), R
/// (NU × NU, positive-definite), P and the bounds of a named model.
pub(super) fn problem(
    info: &dyn ModelInfo,
    model: &[f64],
    o: &RawOcp,
    c: &RawControl,
) -> Result<Problem, ConfigError> {
    let outputs = names(&info.outputs());
    let inputs = names(&info.inputs());
    let q = square("ocp.q", &o.q, outputs.len(), Some(&outputs))?;
    let r = square("ocp.r", &o.r, inputs.len(), Some(&inputs))?;
    Ok(Problem {
        q: positive_semi_definite("ocp.q", &o.q, q)?,
        r: positive_definite("ocp.r", &o.r, r)?,
        terminal: terminal(&o.terminal, info, model)?,
        bounds: bounds(c, &inputs)?,
        state_bounds: state_bounds(c, &names(&info.states()))?,
    })
}

/// The validated [`NamedSpec`].
pub(super) fn spec(
    info: &'static dyn ModelInfo,
    model: Vec<f64>,
    plant: Vec<f64>,
    initial_state: Vec<f64>,
    p: Problem,
) -> NamedSpec {
    NamedSpec {
        info,
        model,
        plant,
        initial_state,
        q: p.q,
        r: p.r,
        terminal: p.terminal,
        bounds: p.bounds,
        state_bounds: p.state_bounds,
    }
}
