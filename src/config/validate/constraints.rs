//! `[control]`'s bounds on the plans, for every model: one number per
//! input or state of the model, each list named by the model's own names;
//! and the weights of the constraints the model declares, one per
//! constraint.

use super::super::raw::RawControl;
use super::super::{ConfigError, Constraints, InputBoundsSpec, StateBoundsSpec};
use super::check::{invalid, per_name};

/// The names of the model's inputs, states, path and terminal constraints.
pub(super) struct Names<'a> {
    pub inputs: &'a [&'static str],
    pub states: &'a [&'static str],
    pub path: &'a [&'static str],
    pub terminal: &'a [&'static str],
}

/// The input and state bounds and the constraints' weights, sized and named
/// by the model's own names.
pub(super) fn constraints(c: &RawControl, names: &Names) -> Result<Constraints, ConfigError> {
    Ok(Constraints {
        input: bounds(c, names.inputs)?,
        state: state_bounds(c, names.states)?,
        path_weight: weights(
            "control.constraint_weight",
            &c.constraint_weight,
            names.path,
            "path",
        )?,
        terminal_weight: weights(
            "control.terminal_constraint_weight",
            &c.terminal_constraint_weight,
            names.terminal,
            "terminal",
        )?,
    })
}

/// One positive weight (∞: hard) per constraint of the kind `what` named
/// `names`; all hard when not given.
fn weights(
    key: &str,
    v: &Option<Vec<f64>>,
    names: &[&str],
    what: &str,
) -> Result<Vec<f64>, ConfigError> {
    let Some(v) = v else {
        return Ok(vec![f64::INFINITY; names.len()]);
    };
    if names.is_empty() {
        return Err(invalid(
            key,
            format!("{v:?}"),
            format!("the model declares no {what} constraints (rhcd models lists each model's)"),
        ));
    }
    if v.len() != names.len() {
        return Err(invalid(
            key,
            format!("{v:?}"),
            format!(
                "expected {} ({}): a positive weight each, inf for a hard constraint",
                match names.len() {
                    1 => "1 number".to_string(),
                    n => format!("{n} numbers"),
                },
                names.join(", ")
            ),
        ));
    }
    match v.iter().position(|w| w.is_nan() || *w <= 0.0) {
        Some(j) => Err(invalid(
            key,
            format!("{v:?}"),
            format!(
                "{}'s weight must be positive (inf for a hard constraint)",
                names[j]
            ),
        )),
        None => Ok(v.clone()),
    }
}

/// `control.input_min` and `control.input_max`: both or neither, one number
/// per input each, the lower below the upper. Whether they hold the set
/// point's input is for the model's equilibrium to say, when it is built.
fn bounds(c: &RawControl, inputs: &[&str]) -> Result<Option<InputBoundsSpec>, ConfigError> {
    let b = input_bounds(c, |key, v| per_name(key, v, inputs))?;
    Ok(b.map(|(lo, hi)| InputBoundsSpec { lo, hi }))
}

/// `control.state_min`, `state_max` and `state_weight`: one number per
/// state each, where ±∞ leaves a side free (a bound not given is free on
/// every state), the lower below the upper, each weight positive (∞, the
/// default: hard). A weight without bounds weighs nothing and is refused.
fn state_bounds(c: &RawControl, states: &[&str]) -> Result<Option<StateBoundsSpec>, ConfigError> {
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
    Ok(Some(StateBoundsSpec {
        lo,
        hi,
        weight,
        margin,
    }))
}

/// The lower and upper input bounds, one number per input each.
type Bounds = (Vec<f64>, Vec<f64>);

/// `control.input_min` and `control.input_max`: both or neither, each read by
/// `read` (which checks its length), the lower below the upper in every
/// component.
fn input_bounds(
    c: &RawControl,
    read: impl Fn(&str, &[f64]) -> Result<Vec<f64>, ConfigError>,
) -> Result<Option<Bounds>, ConfigError> {
    match (&c.input_min, &c.input_max) {
        (None, None) => Ok(None),
        (Some(lo), Some(hi)) => {
            let lo_v = read("control.input_min", lo)?;
            let hi_v = read("control.input_max", hi)?;
            if lo_v.iter().zip(&hi_v).any(|(l, h)| l >= h) {
                return Err(invalid(
                    "control.input_max",
                    format!("{hi:?}"),
                    format!("must exceed control.input_min = {lo:?} in every component"),
                ));
            }
            Ok(Some((lo_v, hi_v)))
        }
        (Some(_), None) => Err(invalid(
            "control.input_max",
            "(missing)",
            "required with control.input_min",
        )),
        (None, Some(_)) => Err(invalid(
            "control.input_min",
            "(missing)",
            "required with control.input_max",
        )),
    }
}
