//! Exact solver for a linear model with quadratic cost.
//!
//! For a linear F the Riccati recursion does not depend on x₀, so it runs once
//! at construction (the paper's "parameters computed off-line"); each solve is
//! then a forward roll-out uᵢ = −Kᵢxᵢ and the costate recursion.

use super::{
    Gains, LinearDiscretization, Problem, QuadraticCost, Solution, SolveError, SolveReport, Solver,
    sweep,
};
use nalgebra::SVector;

/// The exact LQ solver (Riccati recursion computed once, roll-out per solve).
#[derive(Clone, Debug)]
pub struct RiccatiSolver<const NX: usize, const NU: usize> {
    gains: Gains<NX, NU>,
}

impl<const NX: usize, const NU: usize> RiccatiSolver<NX, NU> {
    /// Runs the Riccati recursion for `problem`.
    ///
    /// It is the NE sweep itself: for a linear F its Jacobians are constant and
    /// its curvature vanishes, so any trajectory (here zero) gives the gains.
    pub fn new<D: LinearDiscretization<NX, NU>>(
        problem: &Problem<D, QuadraticCost<NX, NU>, NX, NU>,
    ) -> Result<Self, SolveError> {
        if problem.bounds.is_some() {
            return Err(SolveError::Unsupported(
                "input bounds need an iterative solver (DDP)",
            ));
        }
        let mut gains = Gains::zeros(problem.steps);
        let zero = Solution::zeros(problem.steps, problem.dynamics.dt());
        sweep(problem, &zero, &mut gains)?;
        Ok(Self { gains })
    }

    /// The feedback gains of the finite-horizon LQ problem.
    pub fn gains(&self) -> &Gains<NX, NU> {
        &self.gains
    }
}

impl<D: LinearDiscretization<NX, NU>, const NX: usize, const NU: usize>
    Solver<D, QuadraticCost<NX, NU>, NX, NU> for RiccatiSolver<NX, NU>
{
    fn solve(
        &mut self,
        problem: &Problem<D, QuadraticCost<NX, NU>, NX, NU>,
        x0: &SVector<f64, NX>,
        out: &mut Solution<NX, NU>,
        _stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, SolveError> {
        // Its roll-out has no feed-forward: a reference that moves within
        // the horizon (a trajectory reloaded onto a run built for set
        // points) would be solved as if held, so it is refused instead.
        if problem.reference.is_moving() {
            return Err(SolveError::Unsupported(
                "a reference that moves within the horizon needs an iterative solver (DDP)",
            ));
        }
        out.dt = problem.dynamics.dt();
        out.x[0] = *x0;
        for i in 0..problem.steps {
            out.u[i] = -self.gains.k[i] * out.x[i];
            out.x[i + 1] = problem.dynamics.transition(&out.x[i], &out.u[i]);
        }
        out.fill_costates(problem);
        if !out.is_finite() {
            return Err(SolveError::NotFinite);
        }
        Ok(SolveReport {
            iterations: 1,
            converged: true,
            kkt: None,
            cold: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DoubleIntegrator;
    use crate::ocp::{TerminalCost, ZeroOrderHold};
    use nalgebra::SMatrix;

    #[test]
    fn a_reference_moving_within_the_horizon_is_refused_not_solved_as_held() {
        let (q, r) = (
            SMatrix::<f64, 4, 4>::identity(),
            SMatrix::<f64, 2, 2>::identity(),
        );
        let zoh = ZeroOrderHold::new(&DoubleIntegrator, &q, &r, 0.1);
        let stage = zoh.cost;
        let terminal = TerminalCost { p: q };
        let mut p = Problem::new(zoh, QuadraticCost { stage, terminal }, 10);
        let mut solver = RiccatiSolver::new(&p).unwrap();
        let mut out = Solution::zeros(10, 0.1);
        let x0 = SVector::from([1.0, 0.0, 0.0, 0.0]);
        assert!(solver.solve(&p, &x0, &mut out, &|| false).is_ok());
        p.reference
            .moving(|i| SVector::from([0.1 * i as f64, 0.0, 0.0, 0.0]));
        assert!(matches!(
            solver.solve(&p, &x0, &mut out, &|| false),
            Err(SolveError::Unsupported(why)) if why.contains("moves within the horizon")
        ));
    }
}
