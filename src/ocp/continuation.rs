//! Grid continuation for cold solves: solve on a coarser grid first, where
//! the multi-start of [`DdpSolver`] is cheap and its basins are wider,
//! then refine on the problem's own grid from that solution prolonged.
//!
//! Measured on the unicycle with |F| ≤ 4, |τ| ≤ 1 at N = 500: a cold
//! multi-start on the fine grid itself settled at 93.65 (a KKT point, the
//! peers reach 93.31), while the same multi-start at N = 100, each input held
//! over five fine steps, refines to 93.3137 in two iterations.

use super::{Cost, DdpSolver, Discretization, Problem, Solution, SolveError, SolveReport, Solver};
use nalgebra::SVector;

/// The coarse grid has at least this many steps.
pub const MIN_COARSE_STEPS: usize = 100;

/// Grids of fewer steps are solved on their own: measured on the stored
/// unicycle cases at N = 200 and 250, the multi-start on the fine grid
/// itself reached every peer optimum in a few tens of milliseconds, while
/// the coarse grid's (N = 100) optimum led to poorer local optima of the
/// fine grid in four of 13.
pub const MIN_CONTINUED_STEPS: usize = 400;

/// The coarse grid's factor for a problem of `steps` steps: the
/// [`coarse_factor`] of a grid of at least [`MIN_CONTINUED_STEPS`].
pub fn continued_factor(steps: usize) -> Option<usize> {
    coarse_factor(steps).filter(|_| steps >= MIN_CONTINUED_STEPS)
}

/// The largest factor k ≥ 2 that divides `steps` with at least
/// [`MIN_COARSE_STEPS`] coarse steps left, if any.
pub fn coarse_factor(steps: usize) -> Option<usize> {
    (2..=steps / MIN_COARSE_STEPS)
        .rev()
        .find(|k| steps.is_multiple_of(*k))
}

/// The coarse problem, its solver and buffers.
#[derive(Clone)]
struct Coarse<D, C, const NX: usize, const NU: usize> {
    problem: Problem<D, C, NX, NU>,
    solver: DdpSolver<NX, NU>,
    solution: Solution<NX, NU>,
    prolonged: Vec<SVector<f64, NU>>,
    factor: usize,
}

/// A [`DdpSolver`] whose cold solves start on a coarser grid.
#[derive(Clone)]
pub struct Continuation<D, C, const NX: usize, const NU: usize> {
    fine: DdpSolver<NX, NU>,
    coarse: Option<Coarse<D, C, NX, NU>>,
}

impl<D, C, const NX: usize, const NU: usize> Continuation<D, C, NX, NU>
where
    D: Discretization<NX, NU>,
    C: Cost<NX, NU>,
{
    /// `fine` alone: cold solves are its own multi-start.
    pub fn new(fine: DdpSolver<NX, NU>) -> Self {
        Self { fine, coarse: None }
    }

    /// Cold solves start on `problem`, whose grid step is `factor` fine
    /// steps, solved by `solver` (cold, with the same tail policy).
    pub fn with_coarse(
        mut self,
        problem: Problem<D, C, NX, NU>,
        solver: DdpSolver<NX, NU>,
        factor: usize,
    ) -> Self {
        let solution = Solution::zeros(problem.steps, problem.dynamics.dt());
        self.coarse = Some(Coarse {
            prolonged: vec![SVector::zeros(); problem.steps * factor],
            problem,
            solver,
            solution,
            factor,
        });
        self
    }
}

impl<D, C, const NX: usize, const NU: usize> Solver<D, C, NX, NU> for Continuation<D, C, NX, NU>
where
    D: Discretization<NX, NU>,
    C: Cost<NX, NU>,
{
    fn solve(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        x0: &SVector<f64, NX>,
        out: &mut Solution<NX, NU>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, SolveError> {
        let Some(c) = self.coarse.as_mut().filter(|_| !self.fine.is_warm()) else {
            return self.fine.solve(p, x0, out, stop);
        };
        assert_eq!(
            c.prolonged.len(),
            p.steps,
            "the coarse grid divides the fine one"
        );
        // The coarse grid keeps the fine one's state bounds and constraints,
        // in the same coordinates (its dynamics and cost are translation
        // invariant).
        c.problem.state_bounds = p.state_bounds;
        c.problem.constraints.clone_from(&p.constraints);
        c.solver.reset();
        let first = c.solver.solve(&c.problem, x0, &mut c.solution, stop)?;
        for (i, u) in c.prolonged.iter_mut().enumerate() {
            *u = c.solution.u[i / c.factor];
        }
        let mut report = self.fine.solve_from(p, x0, &c.prolonged, out, stop)?;
        report.iterations += first.iterations;
        Ok(report)
    }

    fn same_start_next(&mut self) {
        Solver::<D, C, NX, NU>::same_start_next(&mut self.fine);
    }

    fn forget(&mut self) {
        self.fine.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::coarse_factor;

    #[test]
    fn the_coarse_grid_divides_the_fine_one_with_enough_steps() {
        assert_eq!(coarse_factor(500), Some(5));
        assert_eq!(coarse_factor(100), None);
        assert_eq!(coarse_factor(199), None);
        assert_eq!(coarse_factor(200), Some(2));
        assert_eq!(coarse_factor(250), Some(2));
        assert_eq!(coarse_factor(1000), Some(10));
        assert_eq!(coarse_factor(997), None); // a prime
    }

    #[test]
    fn only_long_grids_are_continued() {
        use super::continued_factor;
        assert_eq!(continued_factor(200), None);
        assert_eq!(continued_factor(250), None);
        assert_eq!(continued_factor(500), Some(5));
        assert_eq!(continued_factor(1000), Some(10));
    }
}
