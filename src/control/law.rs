//! The fast loop's input law as a pure function of its state and plan.
//!
//! It is shared by the [`super::FastLoop`] and by the optimizer's prediction,
//! which replays the same law against the nominal model: what is predicted is
//! exactly what the fast loop will apply if the model is right.

use super::ladder::{self, Rung};
use super::{Angles, Grid, Lift, Plan, Reference, SafetyConfig};
use crate::ne::correction::{self, Correction};
use crate::ocp::{InputBounds, StateBounds};
use nalgebra::SVector;
use std::sync::Arc;

/// The terminal law u = κ(x, r) the fast loop falls back to without a usable
/// plan (for a linear model −K(x − r); for the unicycle, the output-point law
/// through the feedback linearization). Called on the fast thread: it must not
/// allocate or block.
pub type FallbackLaw<const NX: usize, const NU: usize> =
    Arc<dyn Fn(&SVector<f64, NX>, &SVector<f64, NX>) -> SVector<f64, NU> + Send + Sync>;

/// The nominal model's vector field f(x, u) in the controller's
/// coordinates, which the fast loop integrates between two samples. Called
/// on the fast thread: it must not allocate or block.
pub type VectorField<const NX: usize, const NU: usize> =
    Arc<dyn Fn(&SVector<f64, NX>, &SVector<f64, NU>) -> SVector<f64, NX> + Send + Sync>;

/// Fixed parameters of the fast loop, known at start-up.
#[derive(Clone)]
pub struct LoopConfig<const NX: usize, const NU: usize> {
    /// How the precomputed input is corrected.
    pub correction: Correction,
    /// The time grid (ticks per grid step and per interval, N).
    pub grid: Grid,
    /// The first interval boundary (tick) at which a plan is due; earlier ones
    /// are not deadline misses (nothing is solved before t₁ under prediction).
    pub first_due_tick: u64,
    /// Consecutive deadline misses tolerated before the terminal law takes
    /// over; 0 disables the limit (the fallback then starts only when the
    /// held plan's horizon runs out).
    pub max_consecutive_misses: u32,
    /// The terminal law u = κ(x, r(t)).
    pub fallback: FallbackLaw<NX, NU>,
    /// The nominal model's f: at a tick without a new sample the fast loop
    /// corrects on the last sample propagated with it (None: on the last
    /// sample as it is).
    pub model: Option<VectorField<NX, NU>>,
    /// The reference until the first plan; from then on the terminal law
    /// regulates to the reference of the plan held (the one the optimizer
    /// planned for), so that it follows a moving reference and a reference
    /// changed while running reaches the fast loop only with a plan.
    pub reference: Reference,
    /// A set point's state at rest: r(t) = lift(reference(t)), an
    /// equilibrium of the model with u = 0, so that regulating x − r is the
    /// same problem wherever r is.
    pub lift: Lift<NX>,
    /// U: every input applied is clamped to it.
    pub bounds: Option<InputBounds<NU>>,
    /// The planned states' bounds, in the model's coordinates: the loop
    /// measures how far the robot crosses them (the plans keep to them; the
    /// loop enforces nothing).
    pub state_bounds: Option<StateBounds<NX>>,
    /// The path constraints the model declares, in its coordinates: the
    /// loop measures how far a sample and the input applied to it break
    /// them (the plans keep to them; the loop enforces nothing).
    pub constraints: Option<crate::ocp::PathConstraints<NX, NU>>,
    /// When the safe state trips and how it ends.
    pub safety: SafetyConfig,
    /// The states that are angles: each δx and x − r takes them the short
    /// way round, so that a sample a turn away from the plan (a pole read
    /// at 2π, a heading that counts turns) is the pose it is.
    pub angles: Angles,
    /// What the fast loop estimates beyond the samples ([`super::Estimator`]).
    pub estimator: super::Estimator<NX>,
}

impl<const NX: usize, const NU: usize> LoopConfig<NX, NU> {
    /// `u` clamped to U (unchanged without bounds).
    pub fn clamp(&self, u: SVector<f64, NU>) -> SVector<f64, NU> {
        match &self.bounds {
            Some(b) => b.clamp(&u),
            None => u,
        }
    }
}

/// What the fast loop is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Before the first plan: u = 0 (Algorithm 1, step a).
    Zero,
    /// Following a plan.
    Plan,
    /// The terminal law u = κ(x, r(t)).
    Fallback,
    /// The safe state after a safety trip (a stale or non-finite sample, a
    /// non-finite input): the fast loop holds its last finite input for a
    /// grace time, then applies u = 0. In the law (and so in the
    /// optimizer's prediction) it is u = 0.
    Safe,
}

/// The fast loop's small, copyable state (the plan itself is held apart).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopState<const NX: usize> {
    /// Current mode.
    pub mode: Mode,
    /// Sequence number of the plan followed in `Mode::Plan`.
    pub plan_seq: u64,
    /// Start tick of that plan.
    pub plan_start: u64,
    /// Grid step that `dx` refers to (propagated correction).
    pub step: usize,
    /// δx at the start of grid step `step` (propagated correction).
    pub dx: SVector<f64, NX>,
}

impl<const NX: usize> LoopState<NX> {
    /// The state before any plan: u = 0.
    pub fn initial() -> Self {
        Self {
            mode: Mode::Zero,
            plan_seq: 0,
            plan_start: 0,
            step: 0,
            dx: SVector::zeros(),
        }
    }
}

/// Starts following `plan` at `tick` with the measured state `x`.
///
/// δx is the gap between the measurement and the plan's nominal state at the
/// current offset: on time (offset 0) that is Algorithm 1's
/// δx₀ = x_actual − x_predicted. Returns |δx|.
pub fn adopt<const NX: usize, const NU: usize>(
    loop_config: &LoopConfig<NX, NU>,
    state: &mut LoopState<NX>,
    plan: &Plan<NX, NU>,
    tick: u64,
    x: &SVector<f64, NX>,
) -> f64 {
    let (step, frac) = loop_config.grid.locate(plan.start_tick, tick);
    let reference = if step == 0 && frac == 0.0 {
        plan.x_pred
    } else if step < loop_config.grid.steps {
        plan.nominal_state(step, frac)
    } else {
        plan.solution.x[loop_config.grid.steps]
    };
    *state = LoopState {
        mode: Mode::Plan,
        plan_seq: plan.seq,
        plan_start: plan.start_tick,
        step,
        dx: loop_config.angles.difference(x, &reference),
    };
    state.dx.norm()
}

/// The input to apply at `tick` for the measured state `x`, inside U.
///
/// `plan` must be the plan `state` follows when `state.mode` is `Plan`. When
/// the plan's horizon has run out the state switches to `Mode::Fallback`
/// ([`ladder::rung`]).
pub fn input<const NX: usize, const NU: usize>(
    loop_config: &LoopConfig<NX, NU>,
    state: &mut LoopState<NX>,
    plan: &Plan<NX, NU>,
    tick: u64,
    x: &SVector<f64, NX>,
) -> SVector<f64, NU> {
    loop_config.clamp(unclamped(loop_config, state, plan, tick, x))
}

/// [`input`] before clamping to U: u* + δu at the plan's offset, the
/// terminal law, or 0, as the [`ladder`] decides.
fn unclamped<const NX: usize, const NU: usize>(
    loop_config: &LoopConfig<NX, NU>,
    state: &mut LoopState<NX>,
    plan: &Plan<NX, NU>,
    tick: u64,
    x: &SVector<f64, NX>,
) -> SVector<f64, NU> {
    let (step, frac) = match ladder::rung(&loop_config.grid, state, tick) {
        Rung::Follow { step, frac } | Rung::Hold { step, frac } => (step, frac),
        Rung::Terminal => return fallback(loop_config, plan, tick, x),
        Rung::Zero => return SVector::zeros(),
    };
    let (sol, gains) = (&plan.solution, &plan.gains);
    match loop_config.correction {
        Correction::None => sol.u[step],
        Correction::Propagated => {
            while state.step < step {
                state.dx = correction::propagate(gains, state.step, &state.dx);
                state.step += 1;
            }
            sol.u[step] + correction::delta_u(gains, step, &state.dx)
        }
        Correction::Feedback => {
            let dx = loop_config
                .angles
                .difference(x, &plan.nominal_state(step, frac));
            sol.u[step] + correction::delta_u(gains, step, &dx)
        }
    }
}

/// The terminal law around the set point r(t) of `tick` of `plan`'s
/// reference, inside U.
pub fn fallback<const NX: usize, const NU: usize>(
    loop_config: &LoopConfig<NX, NU>,
    plan: &Plan<NX, NU>,
    tick: u64,
    x: &SVector<f64, NX>,
) -> SVector<f64, NU> {
    let r = set_point(loop_config, plan, tick);
    let x = loop_config.angles.nearest(x, &r);
    loop_config.clamp((loop_config.fallback)(&x, &r))
}

/// r(t) of `tick` in the model's state: `plan`'s reference, lifted.
pub fn set_point<const NX: usize, const NU: usize>(
    loop_config: &LoopConfig<NX, NU>,
    plan: &Plan<NX, NU>,
    tick: u64,
) -> SVector<f64, NX> {
    (loop_config.lift)(&plan.reference.at(loop_config.grid.time(tick)))
}
