//! The augmented Lagrangian's outer loop (see [`crate::ocp::StateBounds`]):
//! Newton iterations on J plus the penalty of the state bounds and the path
//! constraints at fixed multipliers, then a multiplier update, until the
//! update moves nothing.

use super::DdpSolver;
use crate::ocp::{Cost, Discretization, InputBounds, Problem, RHO_MAX, Solution, SolveError};

/// The penalty grows tenfold when an update leaves the bounds' residual
/// above this share of the one before (the usual rule of the method of
/// multipliers: ρ is large enough once the residual falls fast).
const SLOW: f64 = 0.25;

/// Newton iterations at most between two multiplier updates. Solved to the
/// end, a subproblem can take hundreds of short steps to settle what the
/// next update moves anyway: on the cart-pole with its cart held to
/// |p| ≤ 0.5, capped at 30 the cold solve converged to the peers' best in
/// three of nine stored cases and came within the tolerance's reach in two
/// more; uncapped, in two (tests/data/peer_nmpc_rail.json).
const INNER: usize = 30;

impl<const NX: usize, const NU: usize> DdpSolver<NX, NU> {
    /// Newton iterations from the trajectory in `out` until the KKT
    /// residuals are met, the budget is spent or `stop` (see
    /// [`DdpSolver::newton`]); with state bounds, a multiplier update after
    /// each [`INNER`] iterations at the most, until the bounds' residual is
    /// within the KKT tolerance and the Newton iterations stopped by
    /// themselves. Returns the Newton iterations taken.
    pub(super) fn iterate<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
        out: &mut Solution<NX, NU>,
        budget: usize,
        stop: &dyn Fn() -> bool,
    ) -> Result<usize, SolveError>
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        if !p.has_multipliers() {
            return self.newton(p, bounds, out, budget, stop);
        }
        let (mut taken, mut before) = (0, f64::INFINITY);
        loop {
            let allowed = (budget - taken).min(INNER);
            let newton = self.newton(p, bounds, out, allowed, stop)?;
            taken += newton;
            if newton == 0 || taken >= budget || stop() {
                return Ok(taken);
            }
            let (bounds_residual, path_residual) = out.constraint_residuals(p);
            let residual = bounds_residual.max(path_residual);
            if residual <= self.settings.kkt_tolerance {
                // The bounds are met: done once the Newton iterations
                // stopped by themselves, not at the cap.
                if newton < allowed {
                    return Ok(taken);
                }
                continue;
            }
            out.update_multipliers(p);
            if residual > SLOW * before {
                out.nu.rho = (out.nu.rho * 10.0).min(RHO_MAX);
            }
            before = residual;
            // The residuals measured before the update no longer hold.
            self.checked = None;
        }
    }
}
