//! The plant, its disturbance and the OCP's weights.

use super::super::ConfigError;
use super::super::raw::{PaperPlant, RawDisturbance, RawOcp, RawPlant, RawTerminal};
use super::super::{Disturbance, OcpSpec, PlantKind, PlantSpec, TerminalKind, UnicycleParams};
use super::check::{invalid, numbers};
use super::matrix::{positive_definite, square};
use crate::config::keys::{disturbance as dist, ocp as ocp_keys, plant as keys};
use nalgebra::{SMatrix, Vector2, Vector4};

/// A list (the diagonal) or a list of N rows of N numbers, symmetric positive-definite.
fn spd_matrix<const N: usize>(
    key: &str,
    v: &toml::Value,
) -> Result<SMatrix<f64, N, N>, ConfigError> {
    let m = positive_definite(key, v, square(key, v, N, None)?)?;
    Ok(SMatrix::from_iterator(m.iter().copied()))
}

/// The plant rhcd simulates: `[plant]`, or the `[plant.robot]` of an
/// external one (over `[link]` or ROS 2); with its table's name and whether
/// it is external.
pub(super) fn robot(p: &RawPlant) -> Result<(&'static str, &RawPlant, bool), ConfigError> {
    match p {
        RawPlant::Paper(PaperPlant::External { robot, .. } | PaperPlant::Ros2 { robot }) => {
            if let RawPlant::Paper(
                inner @ (PaperPlant::External { .. } | PaperPlant::Ros2 { .. }),
            ) = &**robot
            {
                return Err(invalid(
                    "plant.robot.kind",
                    super::written_kind(inner),
                    "the robot must be a plant rhcd can simulate (double_integrator, unicycle or a model known by name)",
                ));
            }
            Ok(("plant.robot", robot, true))
        }
        p => Ok(("plant", p, false)),
    }
}

/// True for `plant.kind = "ros2"`.
pub(super) fn over_ros2(p: &RawPlant) -> bool {
    matches!(p, RawPlant::Paper(PaperPlant::Ros2 { .. }))
}

/// A simulated paper plant's keys, under `table` (`plant` or `plant.robot`).
pub(super) fn plant(table: &str, p: &PaperPlant, external: bool) -> Result<PlantSpec, ConfigError> {
    let key = |k: &str| format!("{table}.{k}");
    let (initial_state, substeps, kind) = match p {
        PaperPlant::DoubleIntegrator {
            initial_state,
            substeps,
            ..
        } => (initial_state, *substeps, PlantKind::DoubleIntegrator),
        PaperPlant::Unicycle {
            initial_state,
            substeps,
            theta0,
            mass,
            inertia,
            la,
            ..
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
        PaperPlant::External { .. } | PaperPlant::Ros2 { .. } => unreachable!("handled by robot()"),
    };
    let x0 = numbers::<4>(&key("initial_state"), initial_state, "x1, x2, x3, x4")?;
    keys::SUBSTEPS.check_as(&key("substeps"), substeps)?;
    Ok(PlantSpec {
        kind,
        initial_state: Vector4::from(x0),
        substeps,
        external,
        // Validation reads it for every kind of plant (`rate::declared`).
        state_rate: None,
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

/// `[ocp]` of the paper's models, whose P is computed.
pub(super) fn ocp(o: &RawOcp) -> Result<OcpSpec, ConfigError> {
    let terminal = match o.terminal {
        RawTerminal::Care {} | RawTerminal::Lqr {} => TerminalKind::Care,
        RawTerminal::ChenAllgower { kappa } => TerminalKind::ChenAllgower {
            kappa: ocp_keys::KAPPA.check(kappa)?,
        },
        RawTerminal::Matrix { .. } => {
            return Err(invalid(
                "ocp.terminal.kind",
                "\"matrix\"",
                "a P as written is for a model known by name; the paper's models compute theirs (chen_allgower, or care, also written lqr)",
            ));
        }
    };
    Ok(OcpSpec {
        q: spd_matrix::<4>("ocp.q", &o.q)?,
        r: spd_matrix::<2>("ocp.r", &o.r)?,
        terminal,
    })
}
