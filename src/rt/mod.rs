//! The real-time daemon: the control components on threads in wall-clock time.
//!
//! Four threads: the **plant** integrates the uncertain plant and publishes
//! samples; the **fast loop** ticks on absolute deadlines, adopts plans,
//! corrects and applies the input; the **optimizer** predicts and solves with
//! the deadline t_{k+1}; the **reporter** keeps the statistics and is the only
//! one that logs. DESIGN.md §3 gives the fast thread's rules, §4 the ladder.

mod clock;
mod fast_thread;
mod faults;
mod handoff;
mod optimizer_thread;
mod os;
mod plant_thread;
mod reporter;
mod setup;
mod stats;

pub use stats::Summary;

use crate::config::{Config, ModelKind};
use crate::control::{FastLoop, Plan, Strategy};
use crate::model::Model;
use crate::ocp::{Cost, Discretization, SolveError, Solver};
use crate::setup as build;
use handoff::{Report, Sample};
use nalgebra::SVector;
use setup::{Placement, Timing};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread;

/// Plan boxes in the system: one followed, one pending, one being solved,
/// one in the ring, with one to spare.
const PLANS: usize = 5;
/// Reporter ring: seconds of ticks it can hold before records are dropped.
const REPORT_RING: usize = 4096;
/// Stack of each thread.
const STACK: usize = 512 * 1024;
/// Delay from start-up to tick 0, so that every thread is waiting by then.
const START_DELAY_NS: u64 = 50_000_000;

/// Options of one daemon run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Stop after this many seconds (None: only on `stop`).
    pub duration: Option<f64>,
    /// Write the trace as CSV here (from the reporter thread).
    pub record: Option<PathBuf>,
    /// Called on the fast thread after each tick (tests).
    pub hook: Option<fn(u64)>,
}

/// Why the daemon could not run.
#[derive(Debug, thiserror::Error)]
pub enum RtError {
    /// `ideal` needs zero computation time.
    #[error("strategy ideal cannot run in real time (it needs zero computation time)")]
    Ideal,
    /// The record file could not be created or written.
    #[error("cannot write the record {path}: {source}")]
    Record {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The problem has no solution.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// A thread could not be started.
    #[error("cannot start a thread: {0}")]
    Spawn(std::io::Error),
    /// A thread panicked.
    #[error("the {0} thread panicked")]
    Panicked(&'static str),
}

fn spawn<T: Send + 'static>(
    name: &'static str,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<thread::JoinHandle<T>, RtError> {
    thread::Builder::new()
        .name(name.into())
        .stack_size(STACK)
        .spawn(f)
        .map_err(RtError::Spawn)
}

/// Runs the daemon for `cfg` until `stop` is set or the duration has passed;
/// returns the final summary. The threads stop within a few milliseconds of
/// `stop` (an injected solver delay is cut short too).
pub fn run(cfg: &Config, opts: &RunOptions, stop: Arc<AtomicBool>) -> Result<Summary, RtError> {
    let strategy = cfg.control.strategy;
    if strategy == Strategy::Ideal {
        return Err(RtError::Ideal);
    }
    match cfg.model {
        ModelKind::DoubleIntegrator => {
            run_parts(cfg, opts, stop, build::paper_parts(cfg, strategy, false)?)
        }
        ModelKind::Unicycle => run_parts(
            cfg,
            opts,
            stop,
            build::unicycle_parts(cfg, strategy, false)?,
        ),
    }
}

/// Creates the record file and writes its header (the `simulate` CSV's).
fn open_record(path: &PathBuf, names: &[&str]) -> Result<Box<dyn Write + Send>, RtError> {
    let err = |source| RtError::Record {
        path: path.clone(),
        source,
    };
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(err)?);
    writeln!(w, "{}", names.join(",")).map_err(err)?;
    Ok(Box::new(w))
}

fn run_parts<M, D, C, S, const NX: usize, const NU: usize>(
    cfg: &Config,
    opts: &RunOptions,
    stop: Arc<AtomicBool>,
    parts: build::Parts<M, D, C, S, NX, NU>,
) -> Result<Summary, RtError>
where
    M: Model<NX, NU> + Send + 'static,
    D: Discretization<NX, NU> + Send + 'static,
    C: Cost<NX, NU> + Send + 'static,
    S: Solver<D, C, NX, NU> + Send + 'static,
{
    let rt = cfg.realtime;
    let (notices_tx, notices) = crossbeam_channel::bounded::<String>(16);
    if rt.mlockall
        && let Err(e) = os::lock_memory()
    {
        let _ = notices_tx.try_send(format!("mlockall refused ({e}); memory may page"));
    }
    let build::Parts {
        optimizer,
        law,
        plant,
        cost,
    } = parts;
    let model = optimizer.model();
    let names: Vec<&str> = std::iter::once("t")
        .chain(model.state_names())
        .chain(model.input_names())
        .chain(plant.own_names().iter().copied())
        .collect();
    let record = opts
        .record
        .as_ref()
        .map(|p| open_record(p, &names))
        .transpose()?;

    let (steps, grid_dt) = (cfg.ocp.steps, cfg.ocp.step);
    let fast = FastLoop::new(law.clone(), grid_dt);
    let empty = Sample {
        tick: 0,
        x: plant.measure(),
        own: [0.0; handoff::OWN_MAX],
        own_len: 0,
        max_disturbance: 0.0,
    };
    let (sensor_in, sensor_out) = triple_buffer::triple_buffer(&empty);
    let (actuator_in, actuator_out) = triple_buffer::triple_buffer(&SVector::<f64, NU>::zeros());
    let (plans_tx, plans_rx) = rtrb::RingBuffer::<Box<Plan<NX, NU>>>::new(PLANS);
    let (retired_tx, retired_rx) = rtrb::RingBuffer::<Box<Plan<NX, NU>>>::new(2 * PLANS);
    let (requests_tx, requests_rx) = rtrb::RingBuffer::new(8);
    let (reports_tx, reports_rx) = rtrb::RingBuffer::<Report<NX, NU>>::new(REPORT_RING);
    let (solves_tx, solves_rx) = crossbeam_channel::bounded(256);
    let pool: Vec<_> = (0..PLANS)
        .map(|_| Box::new(Plan::new(steps, grid_dt)))
        .collect();

    let period_ns = (cfg.control.tick * 1e9).round() as u64;
    let timing = Timing {
        epoch_ns: clock::now_ns() + START_DELAY_NS,
        period_ns,
        dt: cfg.control.tick,
    };
    let place = |name, core, priority, slack| Placement {
        name,
        core: rt.pin.then_some(core),
        priority,
        timer_slack_ns: slack,
    };
    let reporter_stop = Arc::new(AtomicBool::new(false));

    let reporter = reporter::Reporter {
        reports: reports_rx,
        solves: solves_rx,
        notices,
        record,
        cost,
        dt: cfg.control.tick,
        sampling_period: cfg.control.sampling_period,
        summary_interval: cfg.summary_interval,
        ticks_per_interval: law.ticks_per_interval,
        first_due_tick: law.first_due_tick,
    };
    let placement = place("reporter", rt.optimizer_core, 0, 0);
    let (n, s) = (notices_tx.clone(), reporter_stop.clone());
    let reporter = spawn("rhcd-reporter", move || {
        placement.apply(&n);
        reporter.run(&s)
    })?;

    let faults = cfg.faults;
    let placement = place("optimizer", rt.optimizer_core, rt.optimizer_priority, 0);
    let worker = optimizer_thread::OptimizerThread {
        optimizer,
        pool,
        requests: requests_rx,
        retired: retired_rx,
        plans: plans_tx,
        records: solves_tx,
        timing,
        faults: faults::Faults::new(faults, 1),
    };
    let (n, s) = (notices_tx.clone(), stop.clone());
    let optimizer = spawn("rhcd-optimizer", move || {
        placement.apply(&n);
        worker.run(&s)
    })?;

    let placement = place("plant", rt.plant_core, rt.plant_priority, rt.timer_slack_ns);
    let plant_faults = faults::Faults::new(faults, 2);
    let (n, s) = (notices_tx.clone(), stop.clone());
    let plant = spawn("rhcd-plant", move || {
        placement.apply(&n);
        plant_thread::run(plant, sensor_in, actuator_out, timing, plant_faults, &s)
    })?;

    let placement = place(
        "fast loop",
        rt.fast_core,
        rt.fast_priority,
        rt.timer_slack_ns,
    );
    let worker = fast_thread::FastThread {
        fast,
        sensor: sensor_out,
        actuator: actuator_in,
        plans: plans_rx,
        retired: retired_tx,
        requests: requests_tx,
        reports: reports_tx,
        timing,
        spin_ns: rt.spin_ns,
        hook: opts.hook,
    };
    let (n, s) = (notices_tx, stop.clone());
    let fast = spawn("rhcd-fast", move || {
        placement.apply(&n);
        worker.run(&s)
    })?;

    let started = clock::now_ns();
    let end = opts.duration.map(|d| started + (d * 1e9) as u64);
    while !stop.load(Ordering::Relaxed) && end.is_none_or(|e| clock::now_ns() < e) {
        clock::sleep_ns(2_000_000);
    }
    stop.store(true, Ordering::Relaxed);
    // The fast loop comes back so that its plan buffers are freed here, not
    // on the fast thread.
    let fast = fast.join().map_err(|_| RtError::Panicked("fast loop"))?;
    plant.join().map_err(|_| RtError::Panicked("plant"))?;
    optimizer
        .join()
        .map_err(|_| RtError::Panicked("optimizer"))?;
    drop(fast);
    reporter_stop.store(true, Ordering::Release);
    let summary = reporter.join().map_err(|_| RtError::Panicked("reporter"))?;
    summary.map_err(|source| RtError::Record {
        path: opts.record.clone().unwrap_or_default(),
        source,
    })
}
