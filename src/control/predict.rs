//! The fast loop's state between two samples: the last sample propagated
//! with the nominal model and the inputs applied since (the paper's
//! prediction, at tick rate).
//!
//! A robot that sends 50 states a second leaves the fast loop 19 ticks in
//! 20 without a new one (at a 1 ms tick). Correcting on the last sample as
//! if it were the state now feeds the Riccati gains an error that grows
//! with its age; one RK4 step of f per tick takes most of it away. Runs on
//! the fast thread: f on stack-held static-size vectors, no allocation.

use super::law::VectorField;
use crate::model::rk4_step;
use nalgebra::SVector;

/// The estimate of the state at the latest tick, and what it was made from.
pub(super) struct Predictor<const NX: usize, const NU: usize> {
    /// The nominal model's f; None: the last sample is held as it is.
    model: Option<VectorField<NX, NU>>,
    /// The state at `at`.
    estimate: SVector<f64, NX>,
    /// The input applied from `at` on.
    applied: SVector<f64, NU>,
    /// The tick of the estimate; None before the first sample.
    at: Option<u64>,
}

impl<const NX: usize, const NU: usize> Predictor<NX, NU> {
    /// A predictor of `model` (None: none) with no sample yet.
    pub(super) fn new(model: Option<VectorField<NX, NU>>) -> Self {
        Self {
            model,
            estimate: SVector::zeros(),
            applied: SVector::zeros(),
            at: None,
        }
    }

    /// The state at `tick`: the sample `x` itself when it is new (or when
    /// there is nothing to predict with), else the estimate carried from
    /// the tick before with the input applied there, over the ticks of
    /// `dt` seconds between. A prediction that is not finite gives way to
    /// the sample: the fast loop's checks judge the sample, not a model.
    pub(super) fn at(
        &mut self,
        tick: u64,
        x: &SVector<f64, NX>,
        new_sample: bool,
        dt: f64,
    ) -> SVector<f64, NX> {
        let predicted = match (&self.model, self.at) {
            (Some(f), Some(at)) if !new_sample && tick > at => {
                let u = self.applied;
                let x = rk4_step(
                    |_, x| f(x, &u),
                    0.0,
                    &self.estimate,
                    dt * (tick - at) as f64,
                );
                x.iter().all(|v| v.is_finite()).then_some(x)
            }
            _ => None,
        };
        self.estimate = predicted.unwrap_or(*x);
        self.at = Some(tick);
        self.estimate
    }

    /// Records the input applied at the latest tick, held until the next.
    pub(super) fn applied(&mut self, u: &SVector<f64, NU>) {
        self.applied = *u;
    }

    /// The estimate of the state at the latest tick.
    pub(super) fn estimate(&self) -> SVector<f64, NX> {
        self.estimate
    }
}
