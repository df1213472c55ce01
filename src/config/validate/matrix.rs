//! Weight matrices as the file writes them: a list (the diagonal) or a list
//! of rows, checked square, finite and symmetric before what each weight
//! needs (positive-definite for R and the paper's Q, positive
//! semi-definite for a named model's Q and P).

use super::super::ConfigError;
use super::check::invalid;
use nalgebra::DMatrix;

/// The n × n matrix written at `key`; `on` (when given) names what its rows
/// are, for the message of a wrong shape.
pub(super) fn square(
    key: &str,
    v: &toml::Value,
    n: usize,
    on: Option<&[&str]>,
) -> Result<DMatrix<f64>, ConfigError> {
    let number = |x: &toml::Value| x.as_float().or_else(|| x.as_integer().map(|i| i as f64));
    let shape = || {
        let on = on.map_or(String::new(), |names| format!(", on {}", names.join(", ")));
        let shape = match n {
            1 => "1 number (or 1 row of 1)".to_string(),
            n => format!("{n} numbers (the diagonal) or {n} rows of {n}"),
        };
        invalid(key, v, format!("expected {shape}{on}"))
    };
    let list = v.as_array().ok_or_else(shape)?;
    let mut m = DMatrix::<f64>::zeros(n, n);
    if list.len() != n {
        return Err(shape());
    }
    if list.iter().all(|x| number(x).is_some()) {
        for (i, x) in list.iter().enumerate() {
            m[(i, i)] = number(x).expect("checked");
        }
    } else {
        for (i, row) in list.iter().enumerate() {
            let row = row.as_array().filter(|r| r.len() == n).ok_or_else(shape)?;
            for (j, x) in row.iter().enumerate() {
                m[(i, j)] = number(x).ok_or_else(shape)?;
            }
        }
    }
    Ok(m)
}

/// Finite and symmetric (to rounding).
fn symmetric(m: &DMatrix<f64>) -> bool {
    m.iter().all(|x| x.is_finite()) && (m - m.transpose()).amax() <= 1e-12 * m.amax().max(1.0)
}

/// `m` (written `v` at `key`) when it is symmetric positive-definite.
pub(super) fn positive_definite(
    key: &str,
    v: &toml::Value,
    m: DMatrix<f64>,
) -> Result<DMatrix<f64>, ConfigError> {
    if symmetric(&m) && m.clone().cholesky().is_some() {
        Ok(m)
    } else {
        Err(invalid(key, v, "must be symmetric positive-definite"))
    }
}

/// `m` (written `v` at `key`) when it is symmetric positive semi-definite:
/// no eigenvalue below zero by more than rounding.
pub(super) fn positive_semi_definite(
    key: &str,
    v: &toml::Value,
    m: DMatrix<f64>,
) -> Result<DMatrix<f64>, ConfigError> {
    let psd = symmetric(&m) && {
        let scale = m.amax().max(1.0);
        let eigen = nalgebra::SymmetricEigen::new(m.clone()).eigenvalues;
        eigen.iter().all(|&l| l >= -1e-12 * scale)
    };
    if psd {
        Ok(m)
    } else {
        Err(invalid(key, v, "must be symmetric positive semi-definite"))
    }
}
