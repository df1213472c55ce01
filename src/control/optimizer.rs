//! The optimizer component: predict x(t_{k+1}), solve from it, sweep.

use super::estimator;
use super::law::{self, LoopConfig, Mode};
use super::trajectory::stage_reference;
use super::{Evaluation, OptimizerError, Plan, Planner, Reference, Request, Strategy};
use crate::model::{Model, rk4_step};
use crate::ocp::{Cost, Discretization, Problem, SolveReport, Solver, sweep};
use nalgebra::SVector;

/// Plans kept for replaying the fast loop in the prediction: the plan in use at
/// t_k may be the latest one published or, after a late delivery, the one before;
/// a third slot holds a plan solved again for the same boundary (a new
/// reference arrived after the first was published), which displaces the first
/// in the fast loop, so that the one before both is still known.
const HISTORY: usize = 3;

/// Predicts, solves and sweeps; owns its solver and the nominal model.
#[derive(Clone)]
pub struct Optimizer<M, D, C, S, const NX: usize, const NU: usize> {
    model: M,
    problem: Problem<D, C, NX, NU>,
    solver: S,
    loop_config: LoopConfig<NX, NU>,
    strategy: Strategy,
    reference: Reference,
    history: [Plan<NX, NU>; HISTORY],
    newest: usize,
}

impl<M, D, C, S, const NX: usize, const NU: usize> Optimizer<M, D, C, S, NX, NU>
where
    M: Model<NX, NU>,
    D: Discretization<NX, NU>,
    C: Cost<NX, NU>,
    S: Solver<D, C, NX, NU>,
{
    /// An optimizer for `problem` that predicts with `model`, replaying the
    /// fast loop's law with parameters `loop_config` tick by tick.
    pub fn new(
        model: M,
        problem: Problem<D, C, NX, NU>,
        solver: S,
        loop_config: LoopConfig<NX, NU>,
        strategy: Strategy,
    ) -> Self {
        let mut empty = Plan::new(&loop_config.grid);
        empty.seq = u64::MAX; // matches no published plan
        empty.reference = loop_config.reference;
        Self {
            model,
            solver,
            reference: loop_config.reference,
            loop_config,
            strategy,
            history: std::array::from_fn(|_| empty.clone()),
            newest: 0,
            problem,
        }
    }

    /// The nominal model it predicts with.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The problem it solves.
    pub fn problem(&self) -> &Problem<D, C, NX, NU> {
        &self.problem
    }

    /// Solves from `x0` (relative to the set point) into `out` and sweeps
    /// along the solution, all in the solver's coordinates.
    fn solve_and_sweep(
        &mut self,
        x0: SVector<f64, NX>,
        out: &mut Plan<NX, NU>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, OptimizerError> {
        let report = self
            .solver
            .solve(&self.problem, &x0, &mut out.solution, stop)?;
        // A cold solve stopped by its deadline short of its KKT point may be
        // far from any plan (one at a residual of 6.83e3 was adopted before
        // the first plan was solved ahead of tick 0): not a plan. The fast
        // loop's held plan goes on, and the next solve starts cold again,
        // with a deadline of its own, rather than warm from this iterate.
        if report.cold && !report.converged && stop() {
            self.solver.forget();
            return Err(OptimizerError::StoppedCold {
                residual: report.kkt.map_or(f64::INFINITY, |k| k.max()),
            });
        }
        sweep(&self.problem, &out.solution, &mut out.gains).map_err(|cause| {
            match report.converged {
                true => OptimizerError::Solve(cause),
                false => OptimizerError::NoGains {
                    residual: report.kkt.map_or(f64::INFINITY, |k| k.max()),
                    iterations: report.iterations,
                    cause,
                },
            }
        })?;
        Ok(report)
    }
}

impl<M, D, C, S, const NX: usize, const NU: usize> Planner<NX, NU> for Optimizer<M, D, C, S, NX, NU>
where
    M: Model<NX, NU> + Clone + Send + 'static,
    D: Discretization<NX, NU> + Clone + Send + 'static,
    C: Cost<NX, NU> + Clone + Send + 'static,
    S: Solver<D, C, NX, NU> + Clone + Send + 'static,
{
    fn fork(&self) -> Option<Box<dyn Planner<NX, NU> + Send>> {
        Some(Box::new(self.clone()))
    }

    fn forget(&mut self) {
        self.solver.forget();
    }

    fn predict(&self, req: &Request<NX>) -> SVector<f64, NX> {
        let mut state = req.state;
        let plan = match state.mode {
            // Newest first: a plan solved again for the same boundary has the
            // seq of the one it displaced in the fast loop.
            Mode::Plan => (0..HISTORY)
                .map(|back| &self.history[(self.newest + HISTORY - back) % HISTORY])
                .find(|p| p.seq == state.plan_seq),
            _ => None,
        };
        let plan = match plan {
            Some(p) => p,
            None => {
                // A plan we no longer hold: predict with the terminal law.
                if state.mode == Mode::Plan {
                    state.mode = Mode::Fallback;
                }
                &self.history[self.newest]
            }
        };
        let mut x = req.x;
        let push = req.disturbance;
        for tick in req.tick..self.plan_start(req) {
            let u = law::input(&self.loop_config, &mut state, plan, tick, &x);
            let grid = &self.loop_config.grid;
            x = rk4_step(
                |_, x| self.model.f(x, &u) + push,
                grid.time(tick),
                &x,
                grid.tick_period,
            );
        }
        x
    }

    /// The OCP is solved in coordinates relative to the set point r(t_{k+1});
    /// x* is stored back in absolute coordinates.
    fn plan(
        &mut self,
        req: &Request<NX>,
        out: &mut Plan<NX, NU>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, OptimizerError> {
        let start = self.plan_start(req);
        let (seq, x0) = if self.strategy.predicts() {
            (req.k + 1, self.predict(req))
        } else {
            (req.k, req.x)
        };
        let target = (self.loop_config.lift)(&self.reference.at(self.loop_config.grid.time(start)));
        // The plan starts from x₀'s equivalent nearest the set point (a pole
        // upright at 2π is upright): the model's f is periodic in its
        // angles, so the dynamics are the same, and x*, x̂ and the warm start
        // all lie on the set point's branch; the fast loop takes its samples
        // to that branch ([`super::Angles`]).
        let x0 = self.loop_config.angles.nearest(&x0, &target);
        self.problem.retarget(&target);
        // Against a push E d̂ the plan is solved for ũ = u − u_d, u_d the
        // input that holds the set point against it: f(x, ũ + u_d) + E d̂
        // is f(x, ũ) where the inputs enter the disturbed states linearly
        // (the paper's models), so the OCP, its cost's equilibrium and its
        // NE gains are the undisturbed ones in ũ, and U is shifted by −u_d.
        let hold = estimator::holding_input(
            &self.model.f_u(&target, &SVector::zeros()),
            &req.disturbance,
        );
        let written = self.problem.bounds;
        if let Some(b) = &mut self.problem.bounds {
            b.lo -= hold;
            b.hi -= hold;
        }
        stage_reference(&mut self.problem, &self.loop_config, &self.reference, start);
        let solved = self.solve_and_sweep(x0 - target, out, stop);
        self.problem.bounds = written;
        let report = solved?;
        for x in out.solution.x.iter_mut() {
            *x += target;
        }
        for u in out.solution.u.iter_mut() {
            *u += hold;
        }
        let sol = &out.solution;
        let push = req.disturbance;
        for (i, t) in out.tangents.iter_mut().enumerate() {
            *t = [
                self.model.f(&sol.x[i], &sol.u[i]) + push,
                self.model.f(&sol.x[i + 1], &sol.u[i]) + push,
            ];
        }
        out.input_offset = hold;
        out.seq = seq;
        out.start_tick = start;
        out.requested_tick = req.tick;
        out.x_pred = x0;
        out.target = target;
        out.reference = self.reference;
        out.report = report;
        self.newest = (self.newest + 1) % HISTORY;
        self.history[self.newest].copy_from(out);
        Ok(report)
    }

    fn prime(
        &mut self,
        req: &Request<NX>,
        stop: &dyn Fn() -> bool,
    ) -> Result<SolveReport, OptimizerError> {
        // Made once, before the run: nothing timed allocates.
        let mut plan = Plan::new(&self.loop_config.grid);
        let report = self.plan(req, &mut plan, stop)?;
        self.retract();
        self.solver.same_start_next();
        Ok(report)
    }

    fn retract(&mut self) {
        self.history[self.newest].seq = u64::MAX;
        self.newest = (self.newest + HISTORY - 1) % HISTORY;
    }

    fn reference(&self) -> Reference {
        self.reference
    }

    fn set_reference(&mut self, reference: Reference) {
        self.reference = reference;
    }

    fn loop_config(&self) -> &LoopConfig<NX, NU> {
        &self.loop_config
    }

    fn strategy(&self) -> Strategy {
        self.strategy
    }

    fn state_names(&self) -> [&'static str; NX] {
        self.model.state_names()
    }

    fn refuses(&self, reference: &Reference) -> Option<String> {
        // No waypoint: the origin is the set point.
        let origin = [nalgebra::Vector2::zeros()];
        // A trajectory: each of its rows.
        let rows: Vec<nalgebra::Vector2<f64>> = reference
            .trajectory()
            .map(|t| {
                t.rows()
                    .iter()
                    .map(|r| nalgebra::Vector2::new(r[1], r[2]))
                    .collect()
            })
            .unwrap_or_default();
        let points = match (reference.waypoints(), &rows[..]) {
            (_, [_, ..]) => &rows[..],
            ([], []) => &origin[..],
            (points, []) => points,
        };
        points.iter().find_map(|p| {
            let x = (self.loop_config.lift)(&nalgebra::Vector4::new(p.x, 0.0, p.y, 0.0));
            let why = self
                .beyond_bound(&x)
                .or_else(|| self.beyond_terminal_constraint(&x))?;
            Some(format!(
                "the set point [{}, {}] rests at {why}: no plan could come to rest there",
                p.x, p.y
            ))
        })
    }

    fn input_names(&self) -> [&'static str; NU] {
        self.model.input_names()
    }

    fn output_point(&self, x: &SVector<f64, NX>) -> nalgebra::Vector4<f64> {
        self.model.output_point(x)
    }

    fn output_map(&self) -> super::planner::OutputMap<NX> {
        let model = self.model.clone();
        Box::new(move |x| model.output_point(x))
    }

    /// In the solver's coordinates, relative to the plan's set point.
    fn evaluate(&self, plan: &Plan<NX, NU>) -> Evaluation {
        let mut sol = plan.solution.clone();
        for x in sol.x.iter_mut() {
            *x -= plan.target;
        }
        for u in sol.u.iter_mut() {
            *u -= plan.input_offset;
        }
        let mut problem = self.problem.clone();
        problem.retarget(&plan.target);
        if let Some(b) = &mut problem.bounds {
            b.lo -= plan.input_offset;
            b.hi -= plan.input_offset;
        }
        stage_reference(
            &mut problem,
            &self.loop_config,
            &plan.reference,
            plan.start_tick,
        );
        sol.fill_costates(&problem);
        Evaluation {
            cost: sol.cost(&problem),
            kkt: sol.kkt(&problem),
            state_violation: sol.state_violation(&problem),
            constraint_violation: sol.constraint_violation(&problem),
        }
    }
}

impl<M, D, C, S, const NX: usize, const NU: usize> Optimizer<M, D, C, S, NX, NU>
where
    M: Model<NX, NU>,
    D: Discretization<NX, NU>,
    C: Cost<NX, NU>,
{
    /// Where the rest state `x` lies beyond a hard state bound: the state,
    /// its value and the bound (with its margin), as a message says it.
    fn beyond_bound(&self, x: &SVector<f64, NX>) -> Option<String> {
        let sb = self.problem.state_bounds.as_ref()?;
        let (j, upper) = sb.beyond_hard(x)?;
        let (bound, key) = match upper {
            true => (sb.hi[j], "control.state_max"),
            false => (sb.lo[j], "control.state_min"),
        };
        // The plans keep to the bound as written less its margin.
        let written = self
            .loop_config
            .state_bounds
            .as_ref()
            .map_or(bound, |w| match upper {
                true => w.hi[j],
                false => w.lo[j],
            });
        let margin = match written == bound {
            true => String::new(),
            false => format!(", {written} less control.state_margin"),
        };
        Some(format!(
            "{} = {}, beyond its hard bound {bound} ({key}{margin})",
            self.model.state_names()[j],
            x[j]
        ))
    }

    /// Where the rest state `x` breaks a hard terminal constraint.
    fn beyond_terminal_constraint(&self, x: &SVector<f64, NX>) -> Option<String> {
        let (name, g) = self.problem.constraints.as_ref()?.beyond_hard(x)?;
        Some(format!(
            "a state that breaks its hard terminal constraint {name} (g = {g} > 0)"
        ))
    }
}
