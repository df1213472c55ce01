//! The real-time daemon: the control components on threads in wall-clock time.
//!
//! Four threads: the **plant** integrates the uncertain plant and publishes
//! samples; the **fast loop** ticks on absolute deadlines, adopts plans,
//! corrects and applies the input; the **optimizer** predicts and solves with
//! the deadline t_{k+1}; the **reporter** keeps the statistics and is the only
//! one that logs. `docs/design.md` gives the fast thread's rules and the
//! deadline ladder. [`run`] mirrors the simulator's `sim::run`: it builds the parts
//! the config asks for and runs them, here on threads.

mod clock;
mod error;
mod fast_thread;
mod faults;
mod handoff;
mod optimizer_thread;
mod os;
mod placement;
mod plant_thread;
mod reporter;
mod stats;
mod supervisor;
mod threads;
mod timing;

pub use error::RtError;
pub use stats::Summary;

use crate::build::{self, Driver, Parts};
use crate::config::{Config, ConfigError, limits};
use crate::control::{FastLoop, Plan, Strategy, TripCause};
use crate::trace::column_names;
use handoff::{Report, Sample};
use nalgebra::SVector;
use placement::Placement;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use threads::{JOIN_GRACE_NS, join_within, spawn};
use timing::Timing;

/// Plan boxes in the system: one followed, one pending, one being solved,
/// one in the ring, with one to spare.
const PLANS: usize = 5;
/// Reporter ring: seconds of ticks it can hold before records are dropped.
const REPORT_RING: usize = 4096;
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
    /// When set (SIGUSR1), the reporter logs a summary at once and clears it.
    pub summary_now: Arc<AtomicBool>,
}

/// Runs the daemon for `cfg` until `stop` is set or the duration has passed;
/// returns the final summary. The threads stop within a few milliseconds of
/// `stop` (an injected solver delay is cut short too). Nothing starts when
/// the strategy is `ideal` (it needs zero computation time) or the duration
/// is not a positive number of seconds.
pub fn run(cfg: &Config, opts: &RunOptions, stop: Arc<AtomicBool>) -> Result<Summary, RtError> {
    if cfg.control.strategy == Strategy::Ideal {
        return Err(ConfigError::Invalid {
            key: "control.strategy".into(),
            value: "\"ideal\"".into(),
            reason: "ideal needs zero computation time and cannot run in real time; use unmodified, modified or feedback".into(),
        }
        .into());
    }
    if let Some(d) = opts.duration
        && !(d > 0.0 && d <= limits::MAX_RUN_DURATION)
    {
        return Err(ConfigError::Invalid {
            key: "--duration".into(),
            value: crate::config::echo(d.to_string()),
            reason: format!(
                "must be a positive number of seconds, at most {:e}",
                limits::MAX_RUN_DURATION
            ),
        }
        .into());
    }
    tracing::info!(strategy = %cfg.control.strategy, "rhcd starting");
    build::with_parts(cfg, Daemon { opts, stop })?
}

/// The daemon as a driver of the built parts.
struct Daemon<'a> {
    opts: &'a RunOptions,
    stop: Arc<AtomicBool>,
}

impl Driver for Daemon<'_> {
    type Output = Result<Summary, RtError>;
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
fn open_record(path: &PathBuf, names: &[&str]) -> Result<Box<dyn Write + Send>, RtError> {
    use std::os::unix::fs::OpenOptionsExt;
    let err = |source| RtError::Record {
        path: path.clone(),
        source,
    };
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(err)?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "{}", names.join(",")).map_err(err)?;
    Ok(Box::new(w))
}

fn run_parts<const NX: usize, const NU: usize>(
    cfg: &Config,
    opts: &RunOptions,
    stop: Arc<AtomicBool>,
    parts: Parts<NX, NU>,
) -> Result<Summary, RtError> {
    let rt = cfg.realtime;
    let (notices_tx, notices) = crossbeam_channel::bounded::<String>(16);
    if rt.mlockall
        && let Err(e) = os::lock_memory()
    {
        let _ = notices_tx.try_send(format!("mlockall refused ({e}); memory may page"));
    }
    let Parts {
        planner,
        loop_config,
        plant,
        cost,
    } = parts;
    let names = column_names(
        &planner.state_names(),
        &planner.input_names(),
        plant.own_names(),
    );
    let record = opts
        .record
        .as_ref()
        .map(|p| open_record(p, &names))
        .transpose()?;

    let grid = cfg.grid;
    let first_due_tick = loop_config.first_due_tick;
    let fast = FastLoop::new(loop_config);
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
    let pool: Vec<_> = (0..PLANS).map(|_| Box::new(Plan::new(&grid))).collect();

    let timing = Timing::new(clock::now_ns() + START_DELAY_NS, grid);
    let place = |name, core, priority, slack| Placement {
        name,
        core: rt.pin.then_some(core),
        priority,
        timer_slack_ns: slack,
    };
    let reporter_stop = Arc::new(AtomicBool::new(false));
    // The threads stop on `halt`, which only the supervisor sets: a signal
    // (`stop`) is an input of the supervisor, and a thread that has ended
    // before the supervisor looked is then never taken for a dead one.
    let halt = Arc::new(AtomicBool::new(false));
    let fatal = Arc::new(AtomicBool::new(false));
    let dropped_reports = Arc::new(AtomicU64::new(0));
    let fast_beat = Arc::new(AtomicU64::new(0));
    let plant_beat = Arc::new(AtomicU64::new(0));
    // Off the fast thread both: the supervisor writes it, the reporter reads it.
    let thread_trip = Arc::new(parking_lot::Mutex::new(None));

    let reporter = reporter::Reporter {
        reports: reports_rx,
        solves: solves_rx,
        notices,
        record,
        cost,
        grid,
        summary_interval: cfg.summary_interval,
        first_due_tick,
        thread_trip: thread_trip.clone(),
        summary_now: opts.summary_now.clone(),
        dropped_reports: dropped_reports.clone(),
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
        planner,
        pool,
        requests: requests_rx,
        retired: retired_rx,
        plans: plans_tx,
        records: solves_tx,
        timing,
        faults: faults::Faults::new(faults, 1),
    };
    let (n, s) = (notices_tx.clone(), halt.clone());
    let optimizer = spawn("rhcd-optimizer", move || {
        placement.apply(&n);
        worker.run(&s)
    })?;

    let placement = place("plant", rt.plant_core, rt.plant_priority, rt.timer_slack_ns);
    let plant_faults = faults::Faults::new(faults, 2);
    let (n, s, beat) = (notices_tx.clone(), halt.clone(), plant_beat.clone());
    let plant = spawn("rhcd-plant", move || {
        placement.apply(&n);
        plant_thread::run(
            plant,
            sensor_in,
            actuator_out,
            timing,
            plant_faults,
            &s,
            &beat,
        )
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
        fatal: fatal.clone(),
        dropped_reports,
        heartbeat: fast_beat.clone(),
    };
    let (n, s) = (notices_tx, halt.clone());
    let fast = spawn("rhcd-fast", move || {
        placement.apply(&n);
        worker.run(&s)
    })?;

    let started = clock::now_ns();
    let watch = supervisor::Watch {
        stop: &stop,
        fatal: &fatal,
        // At most MAX_RUN_DURATION (validated): no overflow.
        end_ns: opts.duration.map(|d| started + (d * 1e9) as u64),
        heartbeats: [&fast_beat, &plant_beat],
    };
    let ending = watch.wait(|| {
        !(fast.is_finished()
            || plant.is_finished()
            || optimizer.is_finished()
            || reporter.is_finished())
    });
    if let supervisor::Ending::Fatal(cause) = ending {
        *thread_trip.lock() = Some(cause);
    }
    halt.store(true, Ordering::Relaxed);
    // Every thread is joined, whatever happened to the others, so that the
    // reporter still writes the final summary and flushes the record. The
    // fast loop comes back so that its plan buffers are freed here, not on
    // the fast thread.
    let mut panicked = None;
    match join_within(fast, JOIN_GRACE_NS) {
        Some(Ok(fast)) => drop(fast),
        Some(Err(_)) => panicked = panicked.or(Some("fast loop")),
        None => {}
    }
    if matches!(join_within(plant, JOIN_GRACE_NS), Some(Err(_))) {
        panicked = panicked.or(Some("plant"));
    }
    if matches!(join_within(optimizer, JOIN_GRACE_NS), Some(Err(_))) {
        panicked = panicked.or(Some("optimizer"));
    }
    reporter_stop.store(true, Ordering::Release);
    let summary = reporter.join().map_err(|_| RtError::Panicked("reporter"))?;
    if let Some(name) = panicked {
        return Err(RtError::Panicked(name));
    }
    match ending {
        supervisor::Ending::Fatal(cause) => Err(RtError::Tripped(cause)),
        supervisor::Ending::FastLoopTrip => Err(RtError::Tripped(
            summary.last_trip.unwrap_or(TripCause::NonFiniteState),
        )),
        supervisor::Ending::Asked => Ok(summary),
    }
}
