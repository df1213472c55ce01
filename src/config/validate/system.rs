//! The plant, its disturbance and the OCP's weights.

use super::super::ConfigError;
use super::super::raw::{RawDisturbance, RawOcp, RawPlant, RawTerminal};
use super::super::{Disturbance, OcpSpec, PlantKind, PlantSpec, TerminalKind, UnicycleParams};
use super::check::{invalid, numbers};
use crate::config::keys::{disturbance as dist, ocp as ocp_keys, plant as keys};
use nalgebra::{SMatrix, Vector2, Vector4};

/// A list (the diagonal) or a list of N rows of N numbers, symmetric positive-definite.
fn spd_matrix<const N: usize>(
    key: &str,
    v: &toml::Value,
) -> Result<SMatrix<f64, N, N>, ConfigError> {
    let number = |x: &toml::Value| x.as_float().or_else(|| x.as_integer().map(|i| i as f64));
    let shape = || {
        invalid(
            key,
            v,
            format!("expected {N} numbers (the diagonal) or {N} rows of {N}"),
        )
    };
    let list = v.as_array().ok_or_else(shape)?;
    let mut m = SMatrix::<f64, N, N>::zeros();
    if list.len() != N {
        return Err(shape());
    }
    if list.iter().all(|x| number(x).is_some()) {
        for (i, x) in list.iter().enumerate() {
            m[(i, i)] = number(x).expect("checked");
        }
    } else {
        for (i, row) in list.iter().enumerate() {
            let row = row.as_array().filter(|r| r.len() == N).ok_or_else(shape)?;
            for (j, x) in row.iter().enumerate() {
                m[(i, j)] = number(x).ok_or_else(shape)?;
            }
        }
    }
    let symmetric = (m - m.transpose()).amax() <= 1e-12 * m.amax().max(1.0);
    if !m.iter().all(|x| x.is_finite()) || !symmetric || m.cholesky().is_none() {
        return Err(invalid(key, v, "must be symmetric positive-definite"));
    }
    Ok(m)
}

/// `[plant]`; an external plant is its `[plant.robot]` with `external` set.
pub(super) fn plant(p: &RawPlant) -> Result<PlantSpec, ConfigError> {
    match p {
        RawPlant::External { robot } => {
            if matches!(**robot, RawPlant::External { .. }) {
                return Err(invalid(
                    "plant.robot.kind",
                    "\"external\"",
                    "the robot must be a plant rhcd can simulate (double_integrator or unicycle)",
                ));
            }
            Ok(PlantSpec {
                external: true,
                ..simulated("plant.robot", robot)?
            })
        }
        p => simulated("plant", p),
    }
}

/// A simulated plant's keys, under `table` (`plant` or `plant.robot`).
fn simulated(table: &str, p: &RawPlant) -> Result<PlantSpec, ConfigError> {
    let key = |k: &str| format!("{table}.{k}");
    let (initial_state, substeps, kind) = match p {
        RawPlant::DoubleIntegrator {
            initial_state,
            substeps,
        } => (initial_state, *substeps, PlantKind::DoubleIntegrator),
        RawPlant::Unicycle {
            initial_state,
            substeps,
            theta0,
            mass,
            inertia,
            la,
        } => (
            initial_state,
            *substeps,
            PlantKind::Unicycle {
                params: UnicycleParams {
                    mass: keys::MASS.check_as(&key("mass"), *mass)?,
                    inertia: keys::INERTIA.check_as(&key("inertia"), *inertia)?,
                    la: keys::LA.check_as(&key("la"), *la)?,
                },
                theta0: keys::THETA0.check_as(&key("theta0"), *theta0)?,
            },
        ),
        RawPlant::External { .. } => unreachable!("handled by plant()"),
    };
    let x0 = numbers::<4>(&key("initial_state"), initial_state, "x1, x2, x3, x4")?;
    keys::SUBSTEPS.check_as(&key("substeps"), substeps)?;
    Ok(PlantSpec {
        kind,
        initial_state: Vector4::from(x0),
        substeps,
        external: false,
    })
}

/// An acceleration within ±[`crate::config::limits::MAX_DISTURBANCE`] (the
/// range of `disturbance.amplitude`).
fn accel(key: &str, v: f64) -> Result<f64, ConfigError> {
    dist::AMPLITUDE.check_as(key, v)
}

pub(super) fn disturbance(d: &RawDisturbance) -> Result<Disturbance, ConfigError> {
    Ok(match d {
        RawDisturbance::None {} => Disturbance::None,
        RawDisturbance::Paper { amplitude } => Disturbance::Paper {
            amplitude: dist::AMPLITUDE.check(*amplitude)?,
        },
        RawDisturbance::Constant { accel: a } => {
            let a = numbers::<2>("disturbance.accel", a, "ax, ay")?;
            for v in a {
                accel("disturbance.accel", v)?;
            }
            Disturbance::Constant {
                accel: Vector2::from(a),
            }
        }
        RawDisturbance::Sine {
            amplitude,
            frequency,
            phase,
        } => Disturbance::Sine {
            amplitude: dist::AMPLITUDE.check(*amplitude)?,
            frequency: dist::FREQUENCY.check(*frequency)?,
            phase: dist::PHASE.check(*phase)?,
        },
        RawDisturbance::Gust { std, hold, seed } => Disturbance::Gust {
            std: dist::STD.check(*std)?,
            hold: dist::HOLD.check(*hold)?,
            seed: *seed,
        },
    })
}

pub(super) fn ocp(o: &RawOcp) -> Result<OcpSpec, ConfigError> {
    let terminal = match o.terminal {
        RawTerminal::Care {} => TerminalKind::Care,
        RawTerminal::ChenAllgower { kappa } => TerminalKind::ChenAllgower {
            kappa: ocp_keys::KAPPA.check(kappa)?,
        },
    };
    Ok(OcpSpec {
        q: spd_matrix::<4>("ocp.q", &o.q)?,
        r: spd_matrix::<2>("ocp.r", &o.r)?,
        terminal,
    })
}
