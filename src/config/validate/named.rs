//! A model known by name: its parameters, its plant and its weights, each
//! sized and named by the model's description
//! ([`crate::model::ModelInfo`]): a list has one number per state, input or
//! output, and an error names them.

use super::super::raw::{RawNamedModel, RawNamedPlant, RawOcp, RawTerminal};
use super::super::{ConfigError, NamedSpec, NamedTerminal, PlantKind, PlantSpec};
use super::check::{finite, invalid, per_name};
use super::matrix::{positive_definite, positive_semi_definite, square};
use super::names;
use crate::config::keys::{ocp as ocp_keys, plant as plant_keys};
use crate::model::ModelInfo;
use nalgebra::Vector4;

/// `values` (in the description's order, under `table`) when each lies in
/// its declared range and the model takes them; else the error naming the
/// parameter at fault when one alone is (each tried with the others at
/// their defaults), or the table.
fn accepted(table: &str, info: &dyn ModelInfo, values: &[f64]) -> Result<(), ConfigError> {
    let params = info.parameters();
    for (p, &v) in params.iter().zip(values) {
        let key = format!("{table}.{}", p.name);
        let (lo, hi) = p.range;
        if !(lo..=hi).contains(&finite(&key, v)?) {
            return Err(invalid(
                &key,
                v,
                format!(
                    "must be between {lo} and {hi} {} (the {} of the {} model)",
                    p.unit,
                    p.meaning,
                    info.kind()
                ),
            ));
        }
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
        // Validation reads it for every kind of plant (`rate::declared`).
        state_rate: None,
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

/// Everything of a named model but its plant's parameters and state.
pub(super) struct Problem {
    /// `ocp.q`.
    pub q: nalgebra::DMatrix<f64>,
    /// `ocp.r`.
    pub r: nalgebra::DMatrix<f64>,
    /// `[ocp.terminal]`.
    pub terminal: NamedTerminal,
}

/// Q (NY × NY, positive semi-definite: it may leave outputs unweighted), R
/// (NU × NU, positive-definite) and P of a named model.
pub(super) fn problem(
    info: &dyn ModelInfo,
    model: &[f64],
    o: &RawOcp,
) -> Result<Problem, ConfigError> {
    let outputs = names(&info.outputs());
    let inputs = names(&info.inputs());
    let q = square("ocp.q", &o.q, outputs.len(), Some(&outputs))?;
    let r = square("ocp.r", &o.r, inputs.len(), Some(&inputs))?;
    Ok(Problem {
        q: positive_semi_definite("ocp.q", &o.q, q)?,
        r: positive_definite("ocp.r", &o.r, r)?,
        terminal: terminal(&o.terminal, info, model)?,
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
    }
}
