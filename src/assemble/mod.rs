//! The builder: the one place that knows which concrete model,
//! discretization, cost, solver and plant a [`Config`] means. It only builds;
//! the drivers (`sim` and `rt`, above it) run what it builds.
//!
//! Two controllers: the paper's ([`paper`]: double-integrator model of the
//! output point, exact discretization, Riccati solver, or DDP when inputs are
//! bounded) and the direct one ([`unicycle`]: the unicycle itself, RK4,
//! output-point cost, DDP). Their state dimensions differ, so a driver is
//! written once, generic over (NX, NU), and [`with_parts`] calls it with the
//! parts the config asks for: the one dispatch on the model kind.
//! [`with_plant`] is its counterpart for a driver that needs the plant alone.

mod blame;
pub mod constraints;
mod design;
mod estimator;
mod models;
pub mod named;
pub mod paper;
pub mod unicycle;

pub use design::{Design, design};
pub use models::{Builtin, Models, With, builtin_parts, builtin_plant};

use crate::config::{Config, ConfigError};
use crate::control::tryout::Tryout;
use crate::control::{
    Angles, Estimator, FallbackLaw, Lift, LoopConfig, Planner, Strategy, VectorField,
};
use crate::ocp::{DdpSettings, SolveError};
use crate::plant::Plant;
use crate::score::ClosedLoopCost;

/// Everything one controller needs, for either driver.
pub struct Parts<const NX: usize, const NU: usize> {
    /// The optimizer, behind its object-safe trait.
    pub planner: Box<dyn Planner<NX, NU> + Send>,
    /// The fast loop's parameters.
    pub loop_config: LoopConfig<NX, NU>,
    /// The simulated plant, at its initial state.
    pub plant: Box<dyn Plant<NX, NU> + Send>,
    /// The closed-loop cost's integrand.
    pub cost: ClosedLoopCost<NX, NU>,
}

/// A plant alone, for a driver that simulates one without a controller
/// (the robot side of the link, `rhcd plant`): it is built without the
/// design, the OCP or the solver a controller needs.
pub struct PlantParts<const NX: usize, const NU: usize> {
    /// The simulated plant, at its initial state (its own states and
    /// actuators are named by [`Plant::own_names`]).
    pub plant: Box<dyn Plant<NX, NU> + Send>,
    /// Names of the controller's states the plant is measured in.
    pub state_names: [&'static str; NX],
    /// Names of the controller's inputs the plant is driven by.
    pub input_names: [&'static str; NU],
}

/// Why the parts could not be built.
#[derive(Debug, thiserror::Error)]
pub enum AssembleError {
    /// The config's weights admit no design (a κ out of range).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The OCP has no solution the solver can compute.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// A named model the config knows but this program was not built with.
    #[error(
        "model.kind = {0:?} is registered, but this program does not run it (it must be in the models handed to rhcd::cli::main_with)"
    )]
    UnknownModel(String),
}

impl AssembleError {
    /// The configuration error, when that is what it is.
    pub fn config(&self) -> Option<&ConfigError> {
        match self {
            AssembleError::Config(c) => Some(c),
            AssembleError::Solve(_) | AssembleError::UnknownModel(_) => None,
        }
    }
}

/// The configuration error of `key` = `value`, refused for `reason`.
fn invalid(key: &str, value: impl ToString, reason: impl ToString) -> AssembleError {
    AssembleError::Config(ConfigError::Invalid {
        key: key.into(),
        value: value.to_string(),
        reason: reason.to_string(),
    })
}

/// `parts`, tried as [`tried`] says when `tries` (else the caller's config
/// was tried already: one tryout a command, where its reference is accepted).
pub(crate) fn accepted<const NX: usize, const NU: usize>(
    tries: bool,
    cfg: &Config,
    parts: Parts<NX, NU>,
) -> Result<Parts<NX, NU>, AssembleError> {
    if tries { tried(cfg, parts) } else { Ok(parts) }
}

/// `parts` when the controller can honour every waypoint of `cfg`'s
/// `[reference]`, tried as a command is ([`crate::control::tryout`]): the
/// first from the plant's initial state, each other from rest at the one
/// before; with no waypoint, the regulation to the origin from the initial
/// state (that state is then at fault). A controller or plant that cannot
/// be copied is not tried.
fn tried<const NX: usize, const NU: usize>(
    cfg: &Config,
    parts: Parts<NX, NU>,
) -> Result<Parts<NX, NU>, AssembleError> {
    let Some(mut tryout) = Tryout::new(parts.planner.as_ref(), parts.plant.as_ref()) else {
        return Ok(parts);
    };
    let x0 = parts.plant.measure();
    let started = std::time::Instant::now();
    let verdict = tryout.reference(&cfg.reference, Some(&x0), &cfg.safety);
    // Each tryout is a cold solve and some 10 s of closed loop a leg: a
    // command makes one.
    tracing::debug!(
        ms = started.elapsed().as_secs_f64() * 1e3,
        legs = cfg.reference.waypoints().len().max(1),
        "the config's reference tried"
    );
    // An external robot's `[plant.robot]` is what it says it is, its start
    // included.
    let table = if cfg.plant.external {
        "plant.robot"
    } else {
        "plant"
    };
    // As written: a built-in plant's start is in output coordinates, which
    // the controller's state may extend.
    let written = match cfg.model {
        crate::config::ModelKind::Named(_) => x0.as_slice().to_vec(),
        _ => cfg.plant.initial_state.as_slice().to_vec(),
    };
    let key = format!("{table}.initial_state");
    let value = written.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>();
    let value = format!("[{}]", value.join(", "));
    match verdict {
        Ok(()) => Ok(parts),
        Err(r) => Err(match r.waypoint {
            // The first leg starts at the initial state, which may be what
            // is at fault: the line names both.
            Some(i) => {
                let p = cfg.reference.waypoints()[i];
                let why = if i == 0 {
                    format!("the way to it from {key} = {value}: {}", r.why)
                } else {
                    r.why
                };
                invalid(
                    &format!("reference.waypoints[{i}]"),
                    format!("[{:?}, {:?}]", p.x, p.y),
                    why,
                )
            }
            None if cfg.reference.trajectory().is_some() => invalid(
                "reference.trajectory",
                "(its first row)",
                format!(
                    "the way to its first set point from {key} = {value}: {}",
                    r.why
                ),
            ),
            None => invalid(
                &key,
                value,
                format!(
                    "with no reference.waypoints the robot is regulated to the origin, and from this start {}",
                    r.why
                ),
            ),
        }),
    }
}

/// A driver, generic over the controller's dimensions.
pub trait Driver: Sized {
    /// What running it produces.
    type Output;
    /// Runs the driver on `parts`, built from `cfg`.
    fn drive<const NX: usize, const NU: usize>(
        self,
        cfg: &Config,
        parts: Parts<NX, NU>,
    ) -> Self::Output;
    /// Runs the driver on a built-in model's parts: `models::builtin_parts(cfg,
    /// self)`. Each driver implements it as that one call, so the built-in
    /// models' controllers are compiled once, in this crate, for each driver;
    /// a user's program that chains its own model onto [`Builtin`] calls them
    /// and compiles the controller for its own model only (a release build
    /// does not share generic code between crates).
    fn drive_builtin(self, cfg: &Config) -> Result<Self::Output, AssembleError>;
    /// Whether the config's reference is tried before the parts are handed
    /// over ([`crate::control::tryout`]); false when the caller tried this
    /// config already, or the run is a comparison of one that was.
    fn tries_reference(&self) -> bool {
        true
    }
}

/// Refuses a config whose paper design is impossible (a κ out of range, a
/// U without u = 0) before any output exists; a named model's design is
/// checked as its parts are built.
pub fn check(cfg: &Config) -> Result<(), AssembleError> {
    use crate::config::ModelKind;
    match cfg.model {
        ModelKind::Named(_) => return Ok(()),
        ModelKind::DoubleIntegrator => paper::constraints(cfg).map(|_| ())?,
        ModelKind::Unicycle => unicycle::constraints(cfg).map(|_| ())?,
    }
    design(cfg).map(|_| ()).map_err(AssembleError::from)
}

/// Builds the parts `cfg` asks for, of a built-in model, and hands them to `driver`.
pub fn with_parts<D: Driver>(cfg: &Config, driver: D) -> Result<D::Output, AssembleError> {
    Builtin.with_parts(cfg, driver)
}

/// A driver of a plant alone, generic over the controller's dimensions.
pub trait PlantDriver: Sized {
    /// What running it produces.
    type Output;
    /// Runs the driver on `plant`, built from `cfg`.
    fn drive<const NX: usize, const NU: usize>(
        self,
        cfg: &Config,
        plant: PlantParts<NX, NU>,
    ) -> Self::Output;
    /// Runs the driver on a built-in model's plant:
    /// `models::builtin_plant(cfg, self)`, for the reason [`Driver::drive_builtin`] gives.
    fn drive_builtin(self, cfg: &Config) -> Result<Self::Output, AssembleError>;
}

/// Builds the plant `cfg` asks for, of a built-in model, in the
/// coordinates of its controller, and hands it to `driver`.
pub fn with_plant<D: PlantDriver>(cfg: &Config, driver: D) -> Result<D::Output, AssembleError> {
    Builtin.with_plant(cfg, driver)
}

/// The fast loop's parameters for `cfg`'s strategy: a predicting strategy
/// holds u = 0 on the first interval (Algorithm 1, step a), so its first plan
/// is due at t₁; `ideal` solves at t₀.
fn loop_config<const NX: usize, const NU: usize>(
    cfg: &Config,
    (fallback, model): (FallbackLaw<NX, NU>, VectorField<NX, NU>),
    lift: Lift<NX>,
    constraints: &constraints::Constraints<NX, NU>,
    (angles, estimator): (Angles, Estimator<NX>),
) -> LoopConfig<NX, NU> {
    let strategy: Strategy = cfg.control.strategy;
    let grid = cfg.grid;
    LoopConfig {
        correction: strategy.correction(),
        grid,
        first_due_tick: if strategy.predicts() {
            grid.ticks_per_interval
        } else {
            0
        },
        max_consecutive_misses: cfg.control.max_consecutive_misses,
        fallback,
        model: Some(model),
        reference: cfg.reference,
        lift,
        bounds: constraints.input,
        state_bounds: constraints.written,
        constraints: constraints.path.clone(),
        safety: cfg.safety,
        angles,
        estimator,
    }
}

/// The DDP settings of both drivers: warm start from the previous plan
/// shifted by one sampling period, stop at the deadline.
fn ddp_settings(cfg: &Config) -> DdpSettings {
    DdpSettings {
        max_iterations: 200,
        tolerance: 1e-10,
        warm_shift: Some(cfg.grid.steps_per_interval()),
        ..Default::default()
    }
}
