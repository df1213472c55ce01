//! The real-time daemon: the control components on threads in wall-clock time.
//!
//! The daemon is a list of components (`component`), one thread each, in
//! start order: the **reporter** keeps the statistics and is the only one
//! that logs; the **optimizer** predicts and solves with the deadline
//! t_{k+1}; the **plant** integrates the uncertain plant and publishes
//! samples (with an external plant, the **link** thread receives the robot's
//! states as samples and sends it the inputs instead); the **fast loop**
//! ticks on absolute deadlines, adopts plans, corrects and applies the
//! input; the **control socket**, when configured, takes commands. What they
//! pass each other and the flags they share are in `handoff`; the
//! **supervisor** watches them from the calling thread. `docs/design.md`
//! gives the fast thread's rules and the deadline ladder. [`run`] mirrors the
//! simulator's `sim::run`: it builds the parts the config asks for and runs
//! them, here on threads.

mod actuator;
mod component;
mod controls;
mod error;
mod fast_thread;
mod faults;
mod first_state;
mod goals;
mod handoff;
mod link_thread;
mod notify;
mod optimizer_thread;
mod plant_thread;
mod reporter;
mod ros2_diagnostics;
mod ros2_transport;
mod source;
mod stats;
mod summary_log;
mod supervisor;
mod threads;
mod timing;
mod trial;
mod trip_log;
mod udp_transport;
pub mod verdict;

pub use controls::LogFilter;
pub use error::RtError;
pub use stats::{Durations, Summary};
pub use summary_log::Stats;
pub use verdict::Verdict;

use crate::assemble::{self, Driver, Parts};
use crate::config::{Config, ConfigError, LoadedFile, limits};
use crate::control::{FastLoop, Plan, Planner, Strategy, TripCause};
use crate::os::{self, clock};
use crate::service::ControlSocket;
use crate::trace::column_names;
use component::Threads;
use handoff::{Report, Shared};
use source::Source;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use supervisor::{Ending, Supervisor};
use timing::Timing;

/// Plan boxes in the system: one followed, one pending, one being solved,
/// one in the ring, with one to spare.
const PLANS: usize = 5;
/// Reporter ring: seconds of ticks it can hold before records are dropped.
const REPORT_RING: usize = 4096;

/// Options of one daemon run.
#[derive(Clone, Default)]
pub struct RunOptions {
    /// Stop after this many seconds (None: only on `stop`).
    pub duration: Option<f64>,
    /// Write the trace as CSV here (from the reporter thread).
    pub record: Option<PathBuf>,
    /// Called on the fast thread after each tick (tests).
    pub hook: Option<fn(u64)>,
    /// When set (SIGUSR1), the reporter logs a summary at once and clears it.
    pub summary_now: Arc<AtomicBool>,
    /// The config's file as loaded: what a reload re-reads and compares
    /// with (None: nothing to reload).
    pub file: Option<LoadedFile>,
    /// When set (SIGHUP), the supervisor reloads the file and clears it.
    pub reload_now: Arc<AtomicBool>,
    /// Sets the log filter on a reload of `report.log_level`.
    pub log_filter: Option<LogFilter>,
    /// The config's reference was tried already by the caller (`rhcd run`
    /// builds the parts once before, to refuse a config before it starts):
    /// not tried again.
    pub reference_tried: bool,
}

/// Runs the daemon for `cfg` until `stop` is set or the duration has passed;
/// returns the final summary. The threads stop within a few milliseconds of
/// `stop` (an injected solver delay is cut short too). Nothing starts when
/// the strategy is `ideal` (it needs zero computation time) or the duration
/// is not a positive number of seconds.
pub fn run(cfg: &Config, opts: &RunOptions, stop: Arc<AtomicBool>) -> Result<Summary, RtError> {
    run_with(&assemble::Builtin, cfg, opts, stop)
}

/// [`run`] for a model of `models`.
pub fn run_with(
    models: &impl assemble::Models,
    cfg: &Config,
    opts: &RunOptions,
    stop: Arc<AtomicBool>,
) -> Result<Summary, RtError> {
    if cfg.control.strategy == Strategy::Ideal {
        return Err(ConfigError::Invalid {
            key: "control.strategy".into(),
            value: "\"ideal\"".into(),
            reason: "ideal needs zero computation time and cannot run in real time; use unmodified, modified or feedback".into(),
        }
        .into());
    }
    limits::run_duration(opts.duration)?;
    tracing::info!(strategy = %cfg.control.strategy, "rhcd starting");
    match &cfg.ros2 {
        Some(r) => tracing::info!(
            topic = r.state_topic.as_str(),
            "ROS 2 robot: waiting for its first state"
        ),
        None if cfg.plant.external => {
            tracing::info!(listen = %cfg.link.listen, "external plant: waiting for the robot's first state")
        }
        None => {}
    }
    models.with_parts(cfg, Daemon { opts, stop })?
}

/// The daemon as a driver of the built parts.
struct Daemon<'a> {
    opts: &'a RunOptions,
    stop: Arc<AtomicBool>,
}

impl Driver for Daemon<'_> {
    type Output = Result<Summary, RtError>;
    fn drive_builtin(self, cfg: &Config) -> Result<Self::Output, assemble::AssembleError> {
        crate::assemble::builtin_parts(cfg, self)
    }
    fn tries_reference(&self) -> bool {
        !self.opts.reference_tried
    }
    fn drive<const NX: usize, const NU: usize>(
        self,
        cfg: &Config,
        parts: Parts<NX, NU>,
    ) -> Self::Output {
        run_parts(cfg, self.opts, self.stop, parts)
    }
}

/// Creates the record file and writes its header (the `simulate` CSV's).
/// It is opened non-blocking, so that a FIFO without a reader is refused at
/// once instead of hanging the start (and a slow one costs records, never
/// control: a write that cannot go through stops the recording).
fn open_record(path: &std::path::Path, names: &[&str]) -> Result<crate::csv::CsvFile, RtError> {
    use crate::csv::{CsvFile, Open};
    CsvFile::create_with_header(path, Open::NoWait, names).map_err(|source| RtError::Record {
        path: path.to_owned(),
        source,
    })
}

/// The first request's problem solved cold before tick 0 counts, from the
/// first state, with the robot in its safe state (the plant not started, a
/// robot sent nothing): the first plan is then a warm solve of the same
/// problem within its deadline, and `READY=1`, which follows the first
/// adoption, comes after it. Returns its time (µs) and iterations for the
/// summary; a failure is logged and leaves the first plan to start cold.
fn prime<const NX: usize, const NU: usize>(
    planner: &mut (dyn Planner<NX, NU> + Send),
    fast: &FastLoop<NX, NU>,
    source: &Source<NX, NU>,
    stop: &AtomicBool,
) -> (f64, u64) {
    let started = clock::now_ns();
    let first = fast.request(0, source.first_state());
    let solved = planner.prime(&first, &|| stop.load(Ordering::Relaxed));
    let solve_us = (clock::now_ns() - started) as f64 / 1e3;
    match solved {
        Ok(report) => {
            tracing::info!(
                solve_ms = solve_us / 1e3,
                iterations = report.iterations,
                converged = report.converged,
                "first plan's cold solve done before tick 0"
            );
            (solve_us, report.iterations as u64)
        }
        Err(e) => {
            tracing::warn!(error = %e, solve_ms = solve_us / 1e3, "the cold solve before tick 0 failed: the first plan starts cold");
            (0.0, 0)
        }
    }
}

/// Wires the parts into components and runs them: the list below is the
/// daemon, in start order (`docs/design.md` shows what each reads and
/// writes); the supervisor watches them on this thread until the run ends.
fn run_parts<const NX: usize, const NU: usize>(
    cfg: &Config,
    opts: &RunOptions,
    stop: Arc<AtomicBool>,
    parts: Parts<NX, NU>,
) -> Result<Summary, RtError> {
    let rt = cfg.realtime;
    // Told with the threads' refusals, once they are placed.
    let mut refused = Vec::new();
    if rt.mlockall
        && let Err(e) = os::lock_memory()
    {
        refused.push(os::Refusal::Mlockall(e));
    }
    let Parts {
        mut planner,
        loop_config,
        plant,
        cost,
    } = parts;
    // An external robot sends the controller's state only.
    let own = if cfg.plant.external {
        &[][..]
    } else {
        plant.own_names()
    };
    let names = column_names(&planner.state_names(), &planner.input_names(), own);
    let record = opts
        .record
        .as_ref()
        .map(|p| open_record(p, &names))
        .transpose()?;

    let grid = cfg.grid;
    let first_due_tick = loop_config.first_due_tick;
    let fast = FastLoop::new(loop_config);
    let started = clock::now_ns();
    // At most MAX_RUN_DURATION (validated): no overflow.
    let end_ns = opts.duration.map(|d| started + (d * 1e9) as u64);
    // The control socket is bound, and served, before the wait for a
    // robot: a bad path is told at once, and `stop` works while waiting.
    let (controls, inlets) = controls::Controls::new(
        cfg,
        opts.file.clone(),
        stop.clone(),
        opts.log_filter.clone(),
    );
    // Commands are tried on copies, never on the optimizer thread's own.
    let tryout = crate::control::tryout::Tryout::new(planner.as_ref(), plant.as_ref());
    // The in-process plant's start was tried at load; a robot's is first
    // known when it speaks.
    let mut first_trial = cfg
        .plant
        .external
        .then(|| crate::control::tryout::Tryout::new(planner.as_ref(), plant.as_ref()))
        .flatten();
    controls
        .set_tryout(tryout.map(|t| Box::new(t) as Box<dyn crate::control::tryout::TryReference>));
    let controls = Arc::new(controls);
    let control_socket = cfg
        .control_socket
        .as_deref()
        .map(ControlSocket::bind)
        .transpose()?;
    // Only a robot is waited for: the in-process plant is there at once.
    let waited_on = control_socket.as_ref().filter(|_| cfg.plant.external);
    let shared = Shared::default();
    let (summaries_tx, summaries) = crossbeam_channel::bounded(2);
    let outside = source::Outside {
        controls: controls.clone(),
        summaries,
        progress: shared.progress.clone(),
    };
    let source = controls::while_waiting(&controls, waited_on, || {
        Source::open(cfg, plant, &stop, end_ns, outside)
    });
    let Some(source) = source? else {
        tracing::info!("stopped before the robot's first state");
        return Ok(Summary::default());
    };
    if let Some(t) = first_trial.as_mut() {
        first_state::tried(cfg, t, &source.first_state())?;
    }
    drop(first_trial);
    controls.started();
    let first_solve = prime(planner.as_mut(), &fast, &source, &stop);
    let (plans_tx, plans_rx) = rtrb::RingBuffer::<Box<Plan<NX, NU>>>::new(PLANS);
    let (retired_tx, retired_rx) = rtrb::RingBuffer::<Box<Plan<NX, NU>>>::new(2 * PLANS);
    let (requests_tx, requests_rx) = rtrb::RingBuffer::new(8);
    let (reports_tx, reports_rx) = rtrb::RingBuffer::<Report<NX, NU>>::new(REPORT_RING);
    let (solves_tx, solves_rx) = crossbeam_channel::bounded(256);
    let pool: Vec<_> = (0..PLANS).map(|_| Box::new(Plan::new(&grid))).collect();

    let timing = Timing::new(
        source.epoch_ns((grid.tick_period * 1e9).round() as u64),
        grid,
    );
    // Where in each period the fast loop wakes, on CLOCK_MONOTONIC: for
    // placing another real-time thread on the core beside it, as
    // `scripts/latency.sh` places cyclictest.
    tracing::info!(
        phase_us = (timing.fast_deadline(0) % timing.period_ns) as f64 / 1e3,
        "fast loop deadlines"
    );
    // The duration bounds the wait for a robot; once it has spoken, it is
    // the duration of control, from tick 0.
    let end_ns = match (&source, opts.duration) {
        (Source::Link { .. }, Some(d)) => Some(timing.epoch_ns + (d * 1e9) as u64),
        _ => end_ns,
    };
    let link = source.link_counters();
    let plant_side = source.wire(timing, inlets.plant, shared.plant_beat.clone(), &rt);

    // An external robot's rate, not declared, is measured: its trips say
    // what to declare.
    let rate_key = match &link {
        Some(c) if cfg.plant.state_rate.is_none() => Some(if c.ros2 {
            "ros2.state_rate"
        } else {
            "plant.state_rate"
        }),
        _ => None,
    };
    let reporter = reporter::Reporter {
        trips: trip_log::TripLog::new(rate_key, 1.0 / grid.tick_period),
        reports: reports_rx,
        solves: solves_rx,
        record,
        cost,
        point: planner.output_map(),
        grid,
        summary_interval: cfg.summary_interval,
        first_due_tick,
        first_solve,
        thread_trip: shared.thread_trip.clone(),
        summary_now: opts.summary_now.clone(),
        dropped_reports: shared.dropped_reports.clone(),
        link,
        commands: inlets.reporter,
        summaries: cfg.ros2.as_ref().map(|_| summaries_tx),
    };
    let optimizer = optimizer_thread::OptimizerThread {
        planner,
        pool,
        requests: requests_rx,
        retired: retired_rx,
        plans: plans_tx,
        records: solves_tx,
        timing,
        faults: faults::Faults::new(cfg.faults, 1),
        commands: inlets.optimizer,
        paused: None,
    };
    let fast = fast_thread::FastThread {
        fast,
        sensor: plant_side.sensor,
        actuator: plant_side.actuator,
        plans: plans_rx,
        retired: retired_tx,
        requests: requests_tx,
        reports: reports_tx,
        timing,
        spin_ns: rt.spin_ns,
        hook: opts.hook,
        fatal: shared.fatal.clone(),
        dropped_reports: shared.dropped_reports.clone(),
        heartbeat: shared.fast_beat.clone(),
        progress: shared.progress.clone(),
        stall: fast_thread::stall_of(&cfg.faults, grid.tick_period),
        live: inlets.fast,
    };
    let components = [
        reporter.component(&rt),
        optimizer.component(&rt),
        plant_side.component,
        fast.component(&rt),
    ]
    .into_iter()
    .chain(control_socket.map(|s| controls::component(controls.clone(), s, &rt)));

    let threads = Threads::start(components, &shared, refused)?;
    let mut supervisor = Supervisor::new(&shared, stop, end_ns, opts.reload_now.clone(), controls);
    let ending = supervisor.wait(|| threads.alive());
    supervisor.halt(ending);
    let summary = threads.join(&shared)?;
    match ending {
        Ending::Fatal(cause) => Err(RtError::Tripped(cause)),
        Ending::FastLoopTrip => Err(RtError::Tripped(
            summary.last_trip.unwrap_or(TripCause::NonFiniteState),
        )),
        Ending::Asked => Ok(summary),
    }
}
