//! The numerical design of the controller from the config's weights: the
//! CARE solution, the LQR gain K (the terminal law of the fallback) and the
//! terminal weight P. It is the first thing built, so a κ out of range is
//! refused, naming its key, before anything runs.

use crate::config::{Config, ConfigError, TerminalKind};
use crate::model::{DoubleIntegrator, LinearModel};
use crate::ocp::terminal::{self, TerminalError};
use nalgebra::SMatrix;

/// P and K for the output point's double integrator (both controllers use
/// them: the direct one puts its cost on the output point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Design {
    /// The terminal weight P.
    pub p: SMatrix<f64, 4, 4>,
    /// The LQR gain K (u = −Kx).
    pub lqr_gain: SMatrix<f64, 2, 4>,
}

/// A matrix on one line, rows in brackets, numbers as error messages show them.
fn compact<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> String {
    let rows: Vec<String> = m
        .row_iter()
        .map(|r| {
            let v: Vec<String> = r
                .iter()
                .map(|x| crate::config::echo(x.to_string()))
                .collect();
            format!("[{}]", v.join(", "))
        })
        .collect();
    crate::config::echo(format!("[{}]", rows.join(", ")))
}

/// Designs P and K from `cfg`'s Q, R and terminal choice.
pub fn design(cfg: &Config) -> Result<Design, ConfigError> {
    let o = &cfg.ocp;
    let model = DoubleIntegrator;
    let (a, b) = (model.a(), model.b());
    let invalid = |key: &str, value: String, reason: String| ConfigError::Invalid {
        key: key.into(),
        value,
        reason,
    };
    // Q and R together decide whether the CARE has a solution.
    let care = terminal::care(&a, &b, &o.q, &o.r).map_err(|e| {
        invalid(
            "ocp.r",
            compact(&o.r),
            format!("with ocp.q = {}: {e}", compact(&o.q)),
        )
    })?;
    let lqr_gain = terminal::lqr_gain(&b, &o.r, &care);
    let p = match o.terminal {
        TerminalKind::Care => care,
        TerminalKind::ChenAllgower { kappa } => terminal::chen_allgower(&a, &b, &o.q, &o.r, kappa)
            .map_err(|e| {
                let reason = match e {
                    TerminalError::KappaOutOfRange { bound, .. } => {
                        format!("out of range: need 0 <= kappa < -max Re eig(A - BK) = {bound:.6}")
                    }
                    other => other.to_string(),
                };
                invalid("ocp.terminal.kappa", kappa.to_string(), reason)
            })?,
    };
    Ok(Design { p, lqr_gain })
}
