//! Offset-free control: an estimate d̂ of a constant push on the
//! derivatives of the states the model declares disturbed
//! ([`crate::model::ModelSpec::DISTURBED`]), learnt from how each new
//! sample differs from the model's prediction of it.
//!
//! Without it a constant push (a slope, a centre of mass off the axle)
//! leaves an offset at the set point: the plans are solved for a model
//! that does not feel it. The observer is the augmented model
//! ẋ = f(x, u) + E d, ḋ = 0 (Pannocchia and Rawlings; Maeder, Borrelli and
//! Morari), with the state measured: at each new sample the state estimate
//! is the sample itself, and d̂ moves by a gain L times the innovation
//! e = x_meas − x̂_pred, where x̂_pred is the last sample carried to this
//! one with f + E d̂ and the inputs applied (`super::predict`).
//!
//! For a linear model the innovation after Δt is e = Γ(Δt) E (d − d̂), with
//! Γ(Δt) = ∫₀^Δt e^{Aτ} dτ. The gain L = α (Eᵀ Γ E)⁻¹ Eᵀ makes the error
//! d − d̂ shrink by (1 − α) per sample; α = 1 − e^{−Δt/τ} makes that
//! e^{−t/τ} in time, whatever the samples' spacing: `estimator.time_constant`
//! is τ. A is the model's ∂f/∂x at the first set point (for the paper's
//! models the disturbed states' rows of A are zero, and Eᵀ Γ E = Δt I).
//!
//! The estimate enters the fast loop's prediction between samples, the
//! optimizer's prediction and, through the input that holds the set point
//! against it, the plans (`super::optimizer`). An estimator of another
//! kind (an EKF, with measurement noise) is a variant of [`Estimator`]
//! beside this one. Runs on the fast thread: static-size, no allocation.

use nalgebra::{SMatrix, SVector};

/// How the fast loop estimates what it does not measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Estimator<const NX: usize> {
    /// Every sample is the exact state, and nothing pushes the robot but
    /// what the model says.
    None,
    /// A constant disturbance on the declared states' derivatives.
    Disturbance(ObserverDesign<NX>),
}

/// The disturbance observer's fixed parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverDesign<const NX: usize> {
    /// 1 on the disturbed states, 0 elsewhere: E Eᵀ as a diagonal.
    pub mask: SVector<f64, NX>,
    /// ∂f/∂x at the first set point, for Γ(Δt).
    pub a: SMatrix<f64, NX, NX>,
    /// τ in seconds: the estimate's error decays as e^{−t/τ}.
    pub time_constant: f64,
}

impl<const NX: usize> ObserverDesign<NX> {
    /// The observer of the states `disturbed` of a model whose ∂f/∂x at
    /// the set point is `a`, with time constant `time_constant` s.
    pub fn new(disturbed: &[usize], a: SMatrix<f64, NX, NX>, time_constant: f64) -> Self {
        let mut mask = SVector::zeros();
        for &i in disturbed.iter().filter(|&&i| i < NX) {
            mask[i] = 1.0;
        }
        Self {
            mask,
            a,
            time_constant,
        }
    }

    /// Γ(Δt) = ∫₀^Δt e^{Aτ} dτ = Σₖ Aᵏ Δt^{k+1} / (k+1)!, summed until
    /// the terms stop counting (at most 20 of them).
    pub fn gamma(&self, dt: f64) -> SMatrix<f64, NX, NX> {
        let mut term = SMatrix::<f64, NX, NX>::identity() * dt;
        let mut sum = term;
        for k in 2..=20 {
            term = self.a * term * (dt / k as f64);
            sum += term;
            if term.amax() <= 1e-17 * sum.amax() {
                break;
            }
        }
        sum
    }

    /// The change of d̂ for innovation `e` over `dt` seconds since the last
    /// sample: α (Eᵀ Γ E)⁻¹ Eᵀ e on the disturbed states, zero elsewhere
    /// (and zero when that block is singular).
    pub fn correction(&self, e: &SVector<f64, NX>, dt: f64) -> SVector<f64, NX> {
        let p = SMatrix::<f64, NX, NX>::from_diagonal(&self.mask);
        let keep = SMatrix::<f64, NX, NX>::identity() - p;
        // The disturbed block of Γ, with the identity on the other states
        // so that the whole is invertible exactly when the block is.
        let block = p * self.gamma(dt) * p + keep;
        let alpha = 1.0 - (-dt / self.time_constant).exp();
        match block.try_inverse() {
            Some(inv) => p * inv * p * e * alpha,
            None => SVector::zeros(),
        }
    }
}

/// The input u_d that holds a set point against the push `push` = E d̂,
/// for a model whose ∂f/∂u there is `b`: the least-squares solution of
/// B u_d = −E d̂ (exact when the inputs reach every disturbed state, which
/// the assembly checks). The plans are solved for ũ = u − u_d, so that
/// the set point's equilibrium input, which the cost weighs inputs from,
/// cancels the push. Zero when BᵀB is singular or there is no push.
pub fn holding_input<const NX: usize, const NU: usize>(
    b: &SMatrix<f64, NX, NU>,
    push: &SVector<f64, NX>,
) -> SVector<f64, NU> {
    if push.iter().all(|v| *v == 0.0) {
        return SVector::zeros();
    }
    match (b.transpose() * b).try_inverse() {
        Some(inv) => -(inv * b.transpose() * push),
        None => SVector::zeros(),
    }
}

/// What the disturbance observer has learnt, for the summaries.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EstimatorStats {
    /// Innovations taken (new samples the observer learnt from).
    pub innovations: u64,
    /// The RMS of |Eᵀ(x_meas − x̂_pred)| over them, in the disturbed
    /// states' units (m/s for a velocity pushed).
    pub innovation_rms: f64,
    /// d̂ on the first two disturbed states, in the order of the states
    /// (units of their derivatives: m/s² on a velocity).
    pub disturbance: [f64; 2],
}

impl EstimatorStats {
    /// The figures of an observer whose estimate is E d̂ = `estimate`, with
    /// `mask` marking the disturbed states.
    pub(super) fn of<const NX: usize>(
        (innovations, sq): (u64, f64),
        estimate: &SVector<f64, NX>,
        mask: &SVector<f64, NX>,
    ) -> Self {
        let mut disturbance = [0.0; 2];
        let disturbed = (0..NX).filter(|&i| mask[i] != 0.0);
        for (slot, i) in disturbance.iter_mut().zip(disturbed) {
            *slot = estimate[i];
        }
        Self {
            innovations,
            innovation_rms: match innovations {
                0 => 0.0,
                n => (sq / n as f64).sqrt(),
            },
            disturbance,
        }
    }
}

/// The disturbance observer's state on the fast thread.
#[derive(Clone, Copy, Debug)]
pub(super) struct Observer<const NX: usize> {
    design: ObserverDesign<NX>,
    /// E d̂, in the states' derivatives' units.
    estimate: SVector<f64, NX>,
    /// Σ |Eᵀ e|² over the innovations taken.
    innovation_sq: f64,
    /// Innovations taken.
    innovations: u64,
}

impl<const NX: usize> Observer<NX> {
    /// The observer of `estimator`, None when it estimates nothing.
    pub(super) fn of(estimator: &Estimator<NX>) -> Option<Self> {
        match *estimator {
            Estimator::None => None,
            Estimator::Disturbance(design) => Some(Self {
                design,
                estimate: SVector::zeros(),
                innovation_sq: 0.0,
                innovations: 0,
            }),
        }
    }

    /// Takes the innovation `e` = sample − prediction, `dt` seconds after
    /// the sample before. A non-finite innovation is no evidence of a push
    /// (the sample is the safe state's business): it is left out.
    pub(super) fn innovate(&mut self, e: &SVector<f64, NX>, dt: f64) {
        let step = self.design.correction(e, dt);
        if dt <= 0.0 || !step.iter().all(|v| v.is_finite()) {
            return;
        }
        self.estimate += step;
        self.innovation_sq += e.component_mul(&self.design.mask).norm_squared();
        self.innovations += 1;
    }

    /// E d̂.
    pub(super) fn estimate(&self) -> SVector<f64, NX> {
        self.estimate
    }

    /// The innovations taken and the sum of their squares on the disturbed
    /// states.
    pub(super) fn innovations(&self) -> (u64, f64) {
        (self.innovations, self.innovation_sq)
    }

    /// The summaries' figures.
    pub(super) fn stats(&self) -> EstimatorStats {
        EstimatorStats::of(self.innovations(), &self.estimate, &self.design.mask)
    }
}

#[cfg(test)]
#[path = "estimator_tests.rs"]
mod tests;
