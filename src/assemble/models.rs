//! Which models a program can run: [`Builtin`] (the paper's two, the
//! cart-pole and the kinematic unicycle) and, chained onto it by
//! [`Models::with`], the models a user's program brings.
//!
//! A driver is generic over the controller's dimensions, so it can only be
//! handed parts whose model type is known where it is compiled: the chain is
//! a type, and a user's `main` compiles rhcd's drivers for its own model by
//! naming it once (`Builtin.with::<MyModel, NX, NU, NY>()`).

use super::{AssembleError, Driver, PlantDriver, accepted, named, paper, unicycle};
use crate::config::{Config, ModelKind};
use crate::model::registry::{self, Info};
use crate::model::{CartPole, KinematicUnicycle, ModelSpec};
use std::marker::PhantomData;

/// A set of models the drivers can be run on.
pub trait Models: Send + Sync + 'static {
    /// Builds the parts `cfg` asks for and hands them to `driver`.
    fn with_parts<D: Driver>(&self, cfg: &Config, driver: D) -> Result<D::Output, AssembleError>;

    /// Builds the plant `cfg` asks for and hands it to `driver`.
    fn with_plant<D: PlantDriver>(
        &self,
        cfg: &Config,
        driver: D,
    ) -> Result<D::Output, AssembleError>;

    /// Makes the models' kinds known to the config (the built-in ones are).
    fn register(&self) {}

    /// These models and `M`, whose kind is `M::KIND`.
    fn with<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>(
        self,
    ) -> With<Self, M, NX, NU, NY>
    where
        Self: Sized,
    {
        With(self, PhantomData)
    }
}

/// The models built into rhcd.
#[derive(Clone, Copy, Debug, Default)]
pub struct Builtin;

/// A named kind no model in the chain has: the program that registered it
/// did not run its model.
fn unknown(kind: &str) -> AssembleError {
    AssembleError::UnknownModel(kind.to_string())
}

impl Models for Builtin {
    fn with_parts<D: Driver>(&self, cfg: &Config, driver: D) -> Result<D::Output, AssembleError> {
        driver.drive_builtin(cfg)
    }

    fn with_plant<D: PlantDriver>(
        &self,
        cfg: &Config,
        driver: D,
    ) -> Result<D::Output, AssembleError> {
        driver.drive_builtin(cfg)
    }
}

/// [`Builtin`]'s parts for `cfg`, handed to `driver`: the body of every
/// [`Driver::drive_builtin`].
pub fn builtin_parts<D: Driver>(cfg: &Config, driver: D) -> Result<D::Output, AssembleError> {
    let tries = driver.tries_reference();
    Ok(match &cfg.model {
        ModelKind::DoubleIntegrator => driver.drive(cfg, accepted(tries, cfg, paper::parts(cfg)?)?),
        ModelKind::Unicycle => driver.drive(cfg, accepted(tries, cfg, unicycle::parts(cfg)?)?),
        ModelKind::Named(spec) => match spec.info.kind() {
            CartPole::KIND => driver.drive(
                cfg,
                accepted(tries, cfg, named::parts::<CartPole, 4, 1, 4>(cfg)?)?,
            ),
            KinematicUnicycle::KIND => driver.drive(
                cfg,
                accepted(tries, cfg, named::parts::<KinematicUnicycle, 3, 2, 2>(cfg)?)?,
            ),
            other => return Err(unknown(other)),
        },
    })
}

/// [`Builtin`]'s plant for `cfg`, handed to `driver`: the body of every
/// [`PlantDriver::drive_builtin`].
pub fn builtin_plant<D: PlantDriver>(cfg: &Config, driver: D) -> Result<D::Output, AssembleError> {
    Ok(match &cfg.model {
        ModelKind::DoubleIntegrator => driver.drive(cfg, paper::plant_parts(cfg)),
        ModelKind::Unicycle => driver.drive(cfg, unicycle::plant_parts(cfg)),
        ModelKind::Named(spec) => match spec.info.kind() {
            CartPole::KIND => driver.drive(cfg, named::plant_parts::<CartPole, 4, 1, 4>(cfg)),
            KinematicUnicycle::KIND => {
                driver.drive(cfg, named::plant_parts::<KinematicUnicycle, 3, 2, 2>(cfg))
            }
            other => return Err(unknown(other)),
        },
    })
}

/// The models of `A` and `M`.
pub struct With<A, M, const NX: usize, const NU: usize, const NY: usize>(A, PhantomData<fn() -> M>);

impl<A, M, const NX: usize, const NU: usize, const NY: usize> With<A, M, NX, NU, NY> {
    /// Whether `cfg` is for `M`.
    fn is_mine(cfg: &Config) -> bool
    where
        M: ModelSpec<NX, NU, NY>,
    {
        matches!(&cfg.model, ModelKind::Named(spec) if spec.info.kind() == M::KIND)
    }
}

impl<A: Models, M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize> Models
    for With<A, M, NX, NU, NY>
{
    fn with_parts<D: Driver>(&self, cfg: &Config, driver: D) -> Result<D::Output, AssembleError> {
        if Self::is_mine(cfg) {
            let tries = driver.tries_reference();
            Ok(driver.drive(
                cfg,
                accepted(tries, cfg, named::parts::<M, NX, NU, NY>(cfg)?)?,
            ))
        } else {
            self.0.with_parts(cfg, driver)
        }
    }

    fn with_plant<D: PlantDriver>(
        &self,
        cfg: &Config,
        driver: D,
    ) -> Result<D::Output, AssembleError> {
        if Self::is_mine(cfg) {
            Ok(driver.drive(cfg, named::plant_parts::<M, NX, NU, NY>(cfg)))
        } else {
            self.0.with_plant(cfg, driver)
        }
    }

    fn register(&self) {
        self.0.register();
        // The description is a zero-sized value: leaking it costs nothing.
        registry::register(Box::leak(Box::new(Info::<M, NX, NU, NY>::new())));
    }
}
