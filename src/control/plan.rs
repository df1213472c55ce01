//! A plan: one OCP solution with its NE gains, ready for the fast loop.

use super::{Grid, Reference};
use crate::ne::correction;
use crate::ocp::{Gains, Solution, SolveReport};
use nalgebra::SVector;

/// What the optimizer publishes for interval k: the solution from the
/// predicted state x̂(t_k), the gains along it, and when it starts.
///
/// Its buffers are sized once (N grid steps) and reused, so publishing and
/// adopting plans never allocates.
///
/// Whether it may be adopted at all (every number finite, u* inside U) is
/// the deadline ladder's call: [`super::ladder::valid`].
#[derive(Clone, Debug, PartialEq)]
pub struct Plan<const NX: usize, const NU: usize> {
    /// Sequence number: the interval k whose start this plan was solved for.
    pub seq: u64,
    /// The fast-loop tick at which the plan starts (t_k).
    pub start_tick: u64,
    /// The tick of the request (the sample) it was solved from.
    pub requested_tick: u64,
    /// The predicted initial state x̂(t_k) the OCP was solved from.
    pub x_pred: SVector<f64, NX>,
    /// The set point the plan regulates to (an equilibrium of the model); the
    /// terminal law falls back to it too.
    pub target: SVector<f64, NX>,
    /// The reference the plan was solved for, r(t) beyond its start too:
    /// what the fast loop's terminal law regulates to while it holds it.
    pub reference: Reference,
    /// Monotonic time (ns) at which the plan was published; 0 in virtual time.
    pub published_ns: u64,
    /// x*, u*, λ* from x̂.
    pub solution: Solution<NX, NU>,
    /// The NE gains along the solution.
    pub gains: Gains<NX, NU>,
    /// How the solve went: iterations, convergence, KKT residuals.
    pub report: SolveReport,
    /// u_d: the input that holds the set point against the disturbance
    /// estimate the plan was solved with (zero without one); u* includes
    /// it, and the OCP weighs u* − u_d.
    pub input_offset: SVector<f64, NU>,
    /// The model's slopes at both ends of each step, [f(x*ᵢ, u*ᵢ), f(x*ᵢ₊₁, u*ᵢ)],
    /// for interpolating x*(τ) between grid nodes.
    pub tangents: Vec<[SVector<f64, NX>; 2]>,
}

impl<const NX: usize, const NU: usize> Plan<NX, NU> {
    /// An empty plan with room for the horizon of `grid`.
    pub fn new(grid: &Grid) -> Self {
        let steps = grid.steps;
        Self {
            seq: 0,
            start_tick: 0,
            requested_tick: 0,
            x_pred: SVector::zeros(),
            target: SVector::zeros(),
            reference: Reference::default(),
            published_ns: 0,
            solution: Solution::zeros(steps, grid.grid_step),
            gains: Gains::zeros(steps),
            tangents: vec![[SVector::zeros(); 2]; steps],
            input_offset: SVector::zeros(),
            report: SolveReport {
                iterations: 0,
                converged: false,
                kkt: None,
                cold: false,
            },
        }
    }

    /// Copies `other` into `self` without allocating.
    pub fn copy_from(&mut self, other: &Self) {
        self.seq = other.seq;
        self.start_tick = other.start_tick;
        self.requested_tick = other.requested_tick;
        self.x_pred = other.x_pred;
        self.target = other.target;
        self.reference = other.reference;
        self.published_ns = other.published_ns;
        self.solution.copy_from(&other.solution);
        self.gains.copy_from(&other.gains);
        self.tangents.copy_from_slice(&other.tangents);
        self.report = other.report;
        self.input_offset = other.input_offset;
    }

    /// x*(τ) at `frac` of grid step `i` (see [`correction::nominal_state`]).
    pub fn nominal_state(&self, i: usize, frac: f64) -> SVector<f64, NX> {
        correction::nominal_state(&self.solution, &self.tangents, i, frac)
    }
}
