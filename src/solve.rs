//! `rhcd solve`: one cold solve of the config's OCP from its initial state —
//! the plan the daemon's first interval would get with zero delay — with
//! what a user needs to judge it: the cost, the iterations, whether the KKT
//! conditions hold and how far off they are, the time, u*₀ and the plan.

use crate::assemble::{self, AssembleError, Driver, Parts};
use crate::config::Config;
use crate::control::{FastLoop, OptimizerError, Plan, Strategy};
use crate::csv::CsvWriter;
use crate::ocp::Kkt;
use std::time::Instant;

/// One cold solve and its plan.
#[derive(Clone, Debug, PartialEq)]
pub struct ColdSolve {
    /// J of the solution (in the solver's coordinates, relative to the set point).
    pub cost: f64,
    /// Solver iterations (all of a multi-start and continuation together).
    pub iterations: usize,
    /// The solver's verdict: the KKT residuals within its tolerance.
    pub converged: bool,
    /// The KKT residuals, measured afresh on the plan.
    pub kkt: Kkt,
    /// The plan's largest state bound violation (a soft bound's, or a hard
    /// one's the solve could not meet), in the state's units.
    pub state_violation: f64,
    /// The plan's largest constraint value g > 0 (a soft constraint's, or a
    /// hard one's the solve could not meet), in the constraint's units.
    pub constraint_violation: f64,
    /// Wall time of the planner's call (solve and NE sweep), µs.
    pub solve_time_us: f64,
    /// u*₀.
    pub u0: Vec<f64>,
    /// The plan's column names: t, the states, the inputs, then for a model
    /// that is not the output point itself, the output point x1…x4.
    pub columns: Vec<&'static str>,
    /// One row per grid node: t, x*ᵢ, u*ᵢ (NaN at the last node), the output point.
    pub rows: Vec<Vec<f64>>,
}

impl ColdSolve {
    /// Writes the plan to `csv`: the columns' header, then one row per grid
    /// node (`solve --out`).
    pub fn write_plan<W: std::io::Write>(&self, csv: &mut CsvWriter<W>) {
        csv.header(&self.columns);
        for row in &self.rows {
            csv.row(row.iter().copied());
        }
    }
}

impl SolveFailed {
    /// The configuration error behind a failed build, if that is what it is.
    pub fn config(&self) -> Option<&crate::config::ConfigError> {
        match self {
            Self::Build(e) => e.config(),
            Self::Planner(_) => None,
        }
    }
}

/// Why the solve could not be done.
#[derive(Debug, thiserror::Error)]
pub enum SolveFailed {
    /// The parts could not be built.
    #[error(transparent)]
    Build(#[from] AssembleError),
    /// The planner failed (the reason is its source, printed after it).
    #[error("the solve failed")]
    Planner(#[from] OptimizerError),
}

/// Solves `cfg`'s OCP once, cold, from its initial state (`ideal`: no
/// prediction).
pub fn run(cfg: &Config) -> Result<ColdSolve, SolveFailed> {
    run_with(&assemble::Builtin, cfg)
}

/// [`run`] for a model of `models`.
pub fn run_with(models: &impl assemble::Models, cfg: &Config) -> Result<ColdSolve, SolveFailed> {
    models.with_parts(&cfg.with_strategy(Strategy::Ideal), Once)?
}

struct Once;

impl Driver for Once {
    type Output = Result<ColdSolve, SolveFailed>;
    fn drive_builtin(self, cfg: &Config) -> Result<Self::Output, AssembleError> {
        crate::assemble::builtin_parts(cfg, self)
    }
    fn drive<const NX: usize, const NU: usize>(
        self,
        cfg: &Config,
        parts: Parts<NX, NU>,
    ) -> Self::Output {
        let Parts {
            mut planner,
            loop_config,
            plant,
            ..
        } = parts;
        let request = FastLoop::new(loop_config).request(0, plant.measure());
        let mut plan = Plan::new(&cfg.grid);
        let started = Instant::now();
        let report = planner.plan(&request, &mut plan, &|| false)?;
        // To 0.1 µs, as the text output prints it: counted in tenths of a
        // microsecond and divided once, so the JSON output carries no float
        // noise such as 1823.4000000000001.
        let solve_time_us = (started.elapsed().as_nanos() as f64 / 100.0).round() / 10.0;
        let measured = planner.evaluate(&plan);
        let states = planner.state_names();
        // The double integrator's state is the output point itself.
        let own_output = states[..] != ["x1", "x2", "x3", "x4"][..];
        let mut columns = vec!["t"];
        columns.extend(states);
        columns.extend(planner.input_names());
        if own_output {
            columns.extend(["x1", "x2", "x3", "x4"]);
        }
        let sol = &plan.solution;
        let rows = (0..=sol.steps())
            .map(|i| {
                let mut row = vec![i as f64 * sol.dt];
                row.extend(sol.x[i].iter());
                match sol.u.get(i) {
                    Some(u) => row.extend(u.iter()),
                    None => row.extend([f64::NAN; NU]),
                }
                if own_output {
                    row.extend(planner.output_point(&sol.x[i]).iter());
                }
                row
            })
            .collect();
        Ok(ColdSolve {
            cost: measured.cost,
            iterations: report.iterations,
            converged: report.converged,
            kkt: measured.kkt,
            state_violation: measured.state_violation,
            constraint_violation: measured.constraint_violation,
            solve_time_us,
            u0: sol.u[0].iter().copied().collect(),
            columns,
            rows,
        })
    }
}
