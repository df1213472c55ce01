//! Which key a named model's failed design is blamed on: the weights
//! (`ocp.q`), or `[model]`'s parameters when the same weights design the
//! model with its declared defaults.

use super::{AssembleError, invalid};
use crate::config::NamedSpec;
use crate::model::ModelSpec;
use crate::model::auto::{jacobians, seeded_jacobian};
use crate::ocp::terminal::{self, TerminalError};
use nalgebra::{DMatrix, SMatrix, Vector2};

/// `q` as plain numbers on one line: its diagonal `[1, 0.5]` when it is
/// diagonal (as `ocp.q` is written), else its rows `[[1, 0.1], [0.1, 2]]`.
pub(super) fn plain(q: &DMatrix<f64>) -> String {
    let list = |v: &mut dyn Iterator<Item = f64>| {
        let v: Vec<String> = v.map(|x| x.to_string()).collect();
        format!("[{}]", v.join(", "))
    };
    if q.is_square() && (q.clone() - DMatrix::from_diagonal(&q.diagonal())).amax() == 0.0 {
        return list(&mut q.diagonal().iter().copied());
    }
    let rows: Vec<String> = q.row_iter().map(|r| list(&mut r.iter().copied())).collect();
    format!("[{}]", rows.join(", "))
}

/// Whether an LQR holds the model with its declared default parameters at
/// the equilibrium of `setpoint`, with these weights: then, when it does
/// not with the config's parameters, the weights are not what is wrong.
pub(super) fn defaults_hold<
    M: ModelSpec<NX, NU, NY>,
    const NX: usize,
    const NU: usize,
    const NY: usize,
>(
    ns: &NamedSpec,
    setpoint: &Vector2<f64>,
) -> bool {
    let defaults: Vec<f64> = M::PARAMETERS.iter().map(|p| p.default).collect();
    let Ok(m) = M::new(&defaults) else {
        return false;
    };
    let x_ref = m.equilibrium(setpoint);
    let (_, a, b) = jacobians(&m, &x_ref, &m.equilibrium_input(&x_ref));
    let (_, c) = seeded_jacobian(|x| m.output(&x), &x_ref);
    let q: SMatrix<f64, NY, NY> = super::named::fixed(&ns.q);
    let r: SMatrix<f64, NU, NU> = super::named::fixed(&ns.r);
    terminal::care(&a, &b, &c.tr_mul(&(q * c)), &r).is_ok()
}

/// The error that blames `[model]`'s parameters (those written away from
/// their defaults) for an LQR the weights give with the defaults.
pub(super) fn parameters_at_fault<
    M: ModelSpec<NX, NU, NY>,
    const NX: usize,
    const NU: usize,
    const NY: usize,
>(
    ns: &NamedSpec,
    what: &str,
    e: &TerminalError,
) -> AssembleError {
    let written: Vec<String> = M::PARAMETERS
        .iter()
        .zip(&ns.model)
        .filter(|(p, v)| p.default != **v)
        .map(|(p, v)| format!("{} = {}", p.name, crate::config::echo(v.to_string())))
        .collect();
    invalid(
        "model",
        format!("{{ {} }}", written.join(", ")),
        format!(
            "no LQR stabilizes the linearization of {} at the set point's equilibrium with these parameters ({e}), so its {what} cannot be designed; with the model's declared defaults, ocp.q and ocp.r give one: the parameters are at fault",
            M::KIND
        ),
    )
}
