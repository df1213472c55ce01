//! The disturbance observer of `[estimator]`, designed from the model's
//! linearization at the first set point.

use super::{AssembleError, invalid};
use crate::config::{Config, EstimatorSpec};
use crate::control::{Estimator, ObserverDesign, holding_input};
use nalgebra::{SMatrix, SVector};

/// The estimator `cfg` asks for, for a model whose states are `names`, of
/// which `disturbed` are pushed, with ∂f/∂x = `a` and ∂f/∂u = `b` at the
/// first set point. Refused when the inputs cannot hold that set point
/// against a push on a disturbed state: an estimate the plans could not
/// cancel would only move the plan's equilibrium off the set point.
pub(super) fn estimator<const NX: usize, const NU: usize>(
    cfg: &Config,
    names: &[&str; NX],
    disturbed: &[usize],
    (a, b): (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>),
) -> Result<Estimator<NX>, AssembleError> {
    if cfg.estimator == EstimatorSpec::None {
        return Ok(Estimator::None);
    }
    let refuse = |why: String| Err(invalid("estimator.kind", "\"disturbance\"", why));
    if disturbed.is_empty() {
        return refuse("the model declares no disturbed state".into());
    }
    for &i in disturbed.iter().filter(|&&i| i < NX) {
        let mut push = SVector::<f64, NX>::zeros();
        push[i] = 1.0;
        let residual = (b * holding_input(&b, &push) + push).norm();
        if residual > 1e-9 {
            return refuse(format!(
                "the model's inputs cannot hold its set point against a push on {} (what no input cancels is {residual:.3} of it): no plan could cancel the estimate",
                names[i]
            ));
        }
    }
    Ok(unchecked(cfg, disturbed, a))
}

/// [`estimator`] without its check, for a model whose inputs reach each
/// of its disturbed states (the double integrator: u₁ and u₂ are the two
/// accelerations pushed).
pub(super) fn unchecked<const NX: usize>(
    cfg: &Config,
    disturbed: &[usize],
    a: SMatrix<f64, NX, NX>,
) -> Estimator<NX> {
    match cfg.estimator {
        EstimatorSpec::None => Estimator::None,
        EstimatorSpec::Disturbance { time_constant } => {
            Estimator::Disturbance(ObserverDesign::new(disturbed, a, time_constant))
        }
    }
}
