//! The interface every OCP solver implements.

use super::{Kkt, Problem, Solution};
use nalgebra::SVector;

/// What a solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveReport {
    /// Iterations taken (1 for a direct solve).
    pub iterations: usize,
    /// True when the KKT residuals are below the solver's tolerance; false
    /// when it stopped at the deadline with its best iterate, or stalled
    /// short of a KKT point.
    pub converged: bool,
    /// The KKT residuals of the solution returned; None from a direct
    /// solver, exact by construction, which does not spend the time on them.
    pub kkt: Option<Kkt>,
    /// True when the solve had no warm start: the first plan's, one after
    /// a failed warm solve, `rhcd solve`'s. A cold iterate stopped short of
    /// its KKT point may be far from any plan; a warm one is no worse than
    /// the plan it started from.
    pub cold: bool,
}

/// Why a solve produced no usable solution.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SolveError {
    /// The reduced Hessian of the Hamiltonian was not positive definite.
    #[error("no strict minimum: Q_uu is not positive definite at grid step {step}")]
    NotPositiveDefinite {
        /// The grid step where the factorization failed.
        step: usize,
    },
    /// The solver produced a non-finite number.
    #[error("the solution is not finite")]
    NotFinite,
    /// The solver cannot handle this problem.
    #[error("unsupported problem: {0}")]
    Unsupported(&'static str),
}

/// Solves Problem 1 from an initial state.
///
/// `stop` tells an iterative solver that its deadline has come: it then returns
/// its best iterate with `converged = false` instead of overrunning.
pub trait Solver<D, C, const NX: usize, const NU: usize> {
    /// Writes x*, u* and λ* from `x0` into `out`.
    fn solve(
        &mut self,
        problem: &Problem<D, C, NX, NU>,
        x0: &SVector<f64, NX>,
        out: &mut Solution<NX, NU>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, SolveError>;

    /// The next solve poses the last one's problem again (the same start):
    /// a warm start then takes the last solution as it is, not shifted by a
    /// sampling period. A solver with no warm start ignores it.
    fn same_start_next(&mut self) {}
    /// Drops the warm start: the next solve starts cold.
    fn forget(&mut self) {}
}
