//! The deterministic virtual-time driver: `rhcd simulate` and `figures`.
//!
//! It runs the same components the daemon runs (plant, fast loop, planner)
//! on a tick counter instead of a clock, and mirrors the daemon's `rt::run`:
//! `sim::run(cfg, opts)` builds the parts `cfg` asks for and runs them. The
//! optimizer's solve takes no virtual time; its plan becomes available exactly
//! at its start, or `simulation.plan_delay_ticks` later to exercise the
//! deadline logic.

mod driver;
pub mod tracking;

pub use crate::trace::Trace;

use crate::assemble::{self, AssembleError, Driver, Models, Parts};
use crate::config::{Config, ConfigError, ModelKind, limits};
use crate::control::{LoopStats, OptimizerError, TripCause};
use crate::trace::RowSink;
pub use tracking::{DwellEnd, TrackingError, TrackingReport};

/// How to run a simulation beyond what the config says.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SimOptions {
    /// Hold u = 0 on the first interval whatever the strategy, as Algorithm 1
    /// does (the predicting strategies always do): with `ideal`, this is the
    /// zero-computation-time controller against which `modified` is exact.
    pub zero_first_interval: bool,
    /// The config's reference was tried already by the caller (or this run
    /// compares with one whose reference was): not tried again.
    pub reference_tried: bool,
    /// Between two samples of `plant.state_rate`, correct on the last
    /// sample as it is instead of carrying it to the tick with the model:
    /// what the fast loop did before it predicted, kept to measure the
    /// prediction against.
    pub hold_samples: bool,
}

/// A finished simulation, whatever the controller's dimensions.
#[derive(Clone, Debug)]
pub struct SimReport {
    /// One row per tick ([`run`]; empty when the rows went to a sink, [`run_into`]).
    pub trace: Trace,
    /// ∫ ℓ(t, x, u) dt over the run.
    pub cost: f64,
    /// The controller's state names and the state after the last tick.
    pub final_state: Vec<(&'static str, f64)>,
    /// The fast loop's counters.
    pub stats: LoopStats,
    /// The largest disturbance norm the plant saw (Proposition 1's b).
    pub max_disturbance: f64,
    /// Failed solves (no plan published for those intervals).
    pub optimizer_failures: u64,
    /// The regulated point's error at the end of each dwell, from the rows.
    pub tracking: TrackingReport,
    /// Why the last failed solve failed.
    pub last_failure: Option<OptimizerError>,
}

impl SimReport {
    /// |x(T_end)| over the controller's state.
    pub fn final_norm(&self) -> f64 {
        self.final_state
            .iter()
            .map(|(_, v)| v * v)
            .sum::<f64>()
            .sqrt()
    }

    /// The fatal safety trip that ended the run early, if one did.
    pub fn fatal_trip(&self) -> Option<TripCause> {
        self.stats.last_trip.filter(|c| c.is_fatal())
    }

    /// True when solves failed and no plan was ever adopted: the run never
    /// followed a plan ([`SimReport::last_failure`] says why the last failed).
    pub fn every_solve_failed(&self) -> bool {
        self.solver_failures() > 0 && self.stats.adoptions == 0
    }

    /// Failed solves plus plans the fast loop rejected (the daemon's
    /// `solver_failures`).
    pub fn solver_failures(&self) -> u64 {
        self.optimizer_failures + self.stats.rejected_plans
    }
}

struct Simulation<'a> {
    opts: SimOptions,
    rows: &'a mut dyn RowSink,
}

impl Driver for Simulation<'_> {
    type Output = SimReport;
    fn drive_builtin(self, cfg: &Config) -> Result<Self::Output, AssembleError> {
        crate::assemble::builtin_parts(cfg, self)
    }
    fn tries_reference(&self) -> bool {
        !self.opts.reference_tried
    }
    fn drive<const NX: usize, const NU: usize>(
        self,
        cfg: &Config,
        mut parts: Parts<NX, NU>,
    ) -> SimReport {
        if self.opts.zero_first_interval {
            parts.loop_config.first_due_tick = cfg.grid.ticks_per_interval;
        }
        if self.opts.hold_samples {
            parts.loop_config.model = None;
        }
        let clock = crate::plant::SampleClock::new(cfg.plant.state_rate, cfg.grid.tick_period);
        let names = parts.planner.state_names();
        let s = &cfg.simulation;
        let run = driver::simulate(
            parts,
            (s.duration_ticks, clock),
            s.plan_delay_ticks,
            self.rows,
        );
        SimReport {
            final_state: names
                .into_iter()
                .zip(run.final_state.iter().copied())
                .collect(),
            trace: Trace::expecting(0),
            cost: run.cost,
            stats: run.stats,
            max_disturbance: run.max_disturbance,
            optimizer_failures: run.optimizer_failures,
            tracking: run.tracking,
            last_failure: run.last_failure,
        }
    }
}

/// Simulates `cfg` (its strategy, duration and plan delay) in virtual time,
/// keeping every row in memory: at most [`limits::MAX_TRACE_TICKS`] ticks.
pub fn run(cfg: &Config, opts: &SimOptions) -> Result<SimReport, AssembleError> {
    run_with(&assemble::Builtin, cfg, opts)
}

/// [`run`] for a model of `models`.
pub fn run_with(
    models: &impl Models,
    cfg: &Config,
    opts: &SimOptions,
) -> Result<SimReport, AssembleError> {
    let ticks = cfg.simulation.duration_ticks;
    if ticks > limits::MAX_TRACE_TICKS {
        return Err(ConfigError::Invalid {
            key: "simulation.duration".into(),
            value: crate::config::echo(cfg.simulation.duration.to_string()),
            reason: format!(
                "at most {} ticks when every row is kept in memory (figures)",
                limits::MAX_TRACE_TICKS
            ),
        }
        .into());
    }
    let mut trace = Trace::expecting(ticks as usize);
    let mut report = run_into_with(models, cfg, opts, &mut trace)?;
    report.trace = trace;
    Ok(report)
}

/// Simulates `cfg` with every row going to `rows` as it is made: memory
/// independent of the duration.
pub fn run_into(
    cfg: &Config,
    opts: &SimOptions,
    rows: &mut dyn RowSink,
) -> Result<SimReport, AssembleError> {
    run_into_with(&assemble::Builtin, cfg, opts, rows)
}

/// [`run_into`] for a model of `models`.
pub fn run_into_with(
    models: &impl Models,
    cfg: &Config,
    opts: &SimOptions,
    rows: &mut dyn RowSink,
) -> Result<SimReport, AssembleError> {
    models.with_parts(cfg, Simulation { opts: *opts, rows })
}

/// The same simulation with the input bounds removed, when `cfg` is of one
/// of the paper's models and has any: what the bounds cost, as the paper's
/// figures compare. Its rows are not kept.
pub fn run_without_bounds(
    cfg: &Config,
    opts: &SimOptions,
) -> Result<Option<SimReport>, AssembleError> {
    if cfg.constraints.input.is_none() || matches!(cfg.model, ModelKind::Named(_)) {
        return Ok(None);
    }
    let mut free = cfg.clone();
    free.constraints.input = None;
    // The reference accepted is the bounded config's, tried by its own run.
    let opts = SimOptions {
        reference_tried: true,
        ..*opts
    };
    run_into(&free, &opts, &mut ()).map(Some)
}
