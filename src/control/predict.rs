//! The fast loop's state between two samples: the last sample propagated
//! with the nominal model and the inputs applied since (the paper's
//! prediction, at tick rate).
//!
//! A robot that sends 50 states a second leaves the fast loop 19 ticks in
//! 20 without a new one (at a 1 ms tick). Correcting on the last sample as
//! if it were the state now feeds the Riccati gains an error that grows
//! with its age; one RK4 step of f per tick takes most of it away. Runs on
//! the fast thread: f on stack-held static-size vectors, no allocation.

use super::estimator::{EstimatorStats, Observer};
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
    /// The tick of the last new sample.
    sampled_at: Option<u64>,
    /// The disturbance observer, when one is configured: its E d̂ is added
    /// to f, and each new sample's innovation corrects it.
    observer: Option<Observer<NX>>,
}

impl<const NX: usize, const NU: usize> Predictor<NX, NU> {
    /// A predictor of `model` (None: none) with no sample yet, and the
    /// disturbance observer `observer` (None: the model is taken as it is).
    pub(super) fn new(model: Option<VectorField<NX, NU>>, observer: Option<Observer<NX>>) -> Self {
        Self {
            model,
            estimate: SVector::zeros(),
            applied: SVector::zeros(),
            at: None,
            sampled_at: None,
            observer,
        }
    }

    /// The state at `tick`: the sample `x` itself when it is new (or when
    /// there is nothing to predict with), else the estimate carried from
    /// the tick before with the input applied there, over the ticks of
    /// `dt` seconds between. A prediction that is not finite gives way to
    /// the sample: the fast loop's checks judge the sample, not a model.
    ///
    /// With an observer, a new sample is predicted too, and the observer
    /// takes the difference (unless `learn` is false: the robot may not be
    /// applying the inputs, as when it is held stopped).
    pub(super) fn at(
        &mut self,
        tick: u64,
        x: &SVector<f64, NX>,
        (new_sample, learn): (bool, bool),
        dt: f64,
    ) -> SVector<f64, NX> {
        let wanted = !new_sample || (learn && self.observer.is_some());
        let push = self.disturbance();
        let predicted = match (&self.model, self.at) {
            (Some(f), Some(at)) if wanted && tick > at => {
                let u = self.applied;
                let x = rk4_step(
                    |_, x| f(x, &u) + push,
                    0.0,
                    &self.estimate,
                    dt * (tick - at) as f64,
                );
                x.iter().all(|v| v.is_finite()).then_some(x)
            }
            _ => None,
        };
        if new_sample {
            if let (Some(obs), Some(pred), Some(last), true) =
                (&mut self.observer, predicted, self.sampled_at, learn)
            {
                obs.innovate(&(x - pred), dt * tick.saturating_sub(last) as f64);
            }
            self.sampled_at = Some(tick);
            self.estimate = *x;
        } else {
            self.estimate = predicted.unwrap_or(*x);
        }
        self.at = Some(tick);
        self.estimate
    }

    /// E d̂: the disturbance observer's estimate on the states'
    /// derivatives (zero without an observer).
    pub(super) fn disturbance(&self) -> SVector<f64, NX> {
        self.observer
            .as_ref()
            .map_or(SVector::zeros(), Observer::estimate)
    }

    /// What the observer has learnt (nothing without one).
    pub(super) fn observer_stats(&self) -> EstimatorStats {
        self.observer
            .as_ref()
            .map_or(EstimatorStats::default(), Observer::stats)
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
