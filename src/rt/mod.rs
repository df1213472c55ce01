//! The real-time daemon: the control components on threads in wall-clock time.
//!
//! Four threads: the **plant** integrates the uncertain plant and publishes
//! samples (with an external plant, the **link** thread receives the robot's
//! states as samples and sends it the inputs instead); the **fast loop**
//! ticks on absolute deadlines, adopts plans, corrects and applies the input;
//! the **optimizer** predicts and solves with the deadline t_{k+1}; the
//! **reporter** keeps the statistics and is the only one that logs. `docs/design.md` gives the fast thread's rules and the
//! deadline ladder. [`run`] mirrors the simulator's `sim::run`: it builds the parts
//! the config asks for and runs them, here on threads.

mod actuator;
pub mod clock;
mod controls;
mod error;
mod fast_thread;
mod faults;
mod handoff;
mod link_thread;
mod notify;
mod optimizer_thread;
mod os;
pub(crate) mod placement;
mod plant_thread;
mod reporter;
mod stats;
mod supervisor;
mod threads;
mod timing;

pub use controls::LogFilter;
pub use error::RtError;
pub use stats::{Durations, Summary};

use crate::assemble::{self, Driver, Parts};
use crate::config::{Config, ConfigError, limits};
use crate::control::{FastLoop, Plan, Strategy, TripCause};
use crate::link::Sequencer;
use crate::link::udp::UdpLink;
use crate::plant::Plant;
use crate::service::ControlSocket;
use crate::trace::column_names;
use actuator::{Actuator, LinkActuator, LinkCommand};
use handoff::{Report, Sample};
use link_thread::{LinkCounters, LinkThread};
use nalgebra::SVector;
use placement::Placement;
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
/// The link thread starts looking for each tick's input this long after the
/// fast loop's deadline (its wake-up latency here: median about 30 µs) and
/// sends it as soon as it is there.
const LINK_SEND_DELAY_NS: u64 = 30_000;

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
    /// The config's file and its keys as written: what a reload re-reads
    /// and compares with (None: nothing to reload).
    pub file: Option<(PathBuf, crate::config::raw::RawConfig)>,
    /// When set (SIGHUP), the supervisor reloads the file and clears it.
    pub reload_now: Arc<AtomicBool>,
    /// Sets the log filter on a reload of `report.log_level`.
    pub log_filter: Option<LogFilter>,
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
    limits::run_duration(opts.duration)?;
    tracing::info!(strategy = %cfg.control.strategy, "rhcd starting");
    if cfg.plant.external {
        tracing::info!(listen = %cfg.link.listen, "external plant: waiting for the robot's first state");
    }
    assemble::with_parts(cfg, Daemon { opts, stop })?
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
fn open_record(path: &std::path::Path, names: &[&str]) -> Result<crate::csv::CsvFile, RtError> {
    use crate::csv::{CsvFile, Open};
    CsvFile::create_with_header(path, Open::NoWait, names).map_err(|source| RtError::Record {
        path: path.to_owned(),
        source,
    })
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
    let Some(source) = Source::open(cfg, plant, &stop, end_ns)? else {
        tracing::info!("stopped before the robot's first state");
        return Ok(Summary::default());
    };
    let (controls, inlets) = controls::Controls::new(
        cfg,
        opts.file.clone(),
        stop.clone(),
        opts.log_filter.clone(),
    );
    let control_socket = cfg
        .control_socket
        .as_deref()
        .map(ControlSocket::bind)
        .transpose()?;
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
    // The duration bounds the wait for a robot; once it has spoken, it is
    // the duration of control, from tick 0.
    let end_ns = match (&source, opts.duration) {
        (Source::Link { .. }, Some(d)) => Some(timing.epoch_ns + (d * 1e9) as u64),
        _ => end_ns,
    };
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
    let progress = Arc::new(fast_thread::Progress::default());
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
        link: source.link_counters(),
        commands: inlets.reporter,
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
        commands: inlets.optimizer,
        paused: None,
    };
    let (n, s) = (notices_tx.clone(), halt.clone());
    let optimizer = spawn("rhcd-optimizer", move || {
        placement.apply(&n);
        worker.run(&s)
    })?;

    let placement = place("plant", rt.plant_core, rt.plant_priority, rt.timer_slack_ns);
    let (n, s, beat) = (notices_tx.clone(), halt.clone(), plant_beat.clone());
    let (plant, sensor_out, actuator) = match source {
        Source::Plant(plant) => {
            let (sensor_in, sensor_out) =
                triple_buffer::triple_buffer(&empty_sample(plant.as_ref()));
            let (actuator_in, actuator_out) =
                triple_buffer::triple_buffer(&SVector::<f64, NU>::zeros());
            let plant_faults = faults::LiveFaults::new(inlets.plant, 2);
            let thread = spawn("rhcd-plant", move || {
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
            let actuator: Box<dyn Actuator<NX, NU>> = Box::new(actuator_in);
            (thread, sensor_out, actuator)
        }
        Source::Link {
            thread: worker,
            first,
            ..
        } => {
            let (sensor_in, sensor_out) = triple_buffer::triple_buffer(&first);
            let (commands_in, commands_out) = triple_buffer::triple_buffer(&LinkCommand::default());
            let thread = spawn("rhcd-link", move || {
                placement.apply(&n);
                worker.run(
                    sensor_in,
                    commands_out,
                    timing,
                    LINK_SEND_DELAY_NS,
                    &s,
                    &beat,
                )
            })?;
            let actuator: Box<dyn Actuator<NX, NU>> = Box::new(LinkActuator {
                commands: commands_in,
                ticks: 0,
            });
            (thread, sensor_out, actuator)
        }
    };

    let placement = place(
        "fast loop",
        rt.fast_core,
        rt.fast_priority,
        rt.timer_slack_ns,
    );
    let worker = fast_thread::FastThread {
        fast,
        sensor: sensor_out,
        actuator,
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
        progress: progress.clone(),
        stall: fast_thread::stall_of(&faults, grid.tick_period),
        live: inlets.fast,
    };
    let (n, s) = (notices_tx.clone(), halt.clone());
    let fast = spawn("rhcd-fast", move || {
        placement.apply(&n);
        worker.run(&s)
    })?;

    let controls = Arc::new(controls);
    let control = control_socket
        .map(|socket| {
            let placement = place("control socket", rt.optimizer_core, 0, 0);
            let (n, s, c) = (notices_tx, halt.clone(), controls.clone());
            spawn("rhcd-control", move || {
                placement.apply(&n);
                socket.serve(&|line| c.handle_line(line), &s);
            })
        })
        .transpose()?;

    let mut notifier = notify::Notifier::from_env(clock::now_ns());
    let mut watch = supervisor::Watch {
        stop: &stop,
        fatal: &fatal,
        end_ns,
        heartbeats: [&fast_beat, &plant_beat],
        on_look: &mut |now| {
            notifier.look(now, &fast_beat, &progress);
            if opts.reload_now.swap(false, Ordering::AcqRel) {
                controls.reload();
            }
        },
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
    notifier.stopping();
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
    if let Some(control) = control
        && matches!(join_within(control, JOIN_GRACE_NS), Some(Err(_)))
    {
        panicked = panicked.or(Some("control socket"));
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

/// The first sample of the in-process plant: its initial state.
fn empty_sample<const NX: usize, const NU: usize>(plant: &dyn Plant<NX, NU>) -> Sample<NX> {
    Sample {
        tick: 0,
        seq: 0,
        stamp_ns: 0,
        x: plant.measure(),
        own: [0.0; handoff::OWN_MAX],
        own_len: 0,
        max_disturbance: 0.0,
    }
}

/// Where samples come from and inputs go.
enum Source<const NX: usize, const NU: usize> {
    /// The in-process plant, on the plant thread.
    Plant(Box<dyn Plant<NX, NU> + Send>),
    /// An external robot, over the link.
    Link {
        /// The link thread, not yet started.
        thread: Box<LinkThread<NX, NU>>,
        /// The robot's first state.
        first: Sample<NX>,
        /// When the robot's states arrive, modulo the tick period (ns).
        phase_ns: u64,
        /// The counters, for the reporter.
        counters: Arc<LinkCounters>,
    },
}

impl<const NX: usize, const NU: usize> Source<NX, NU> {
    /// The plant, or, for an external plant, the link bound and its first
    /// state received (None: `stop` or the end came first).
    fn open(
        cfg: &Config,
        plant: Box<dyn Plant<NX, NU> + Send>,
        stop: &AtomicBool,
        end_ns: Option<u64>,
    ) -> Result<Option<Self>, RtError> {
        if !cfg.plant.external {
            return Ok(Some(Source::Plant(plant)));
        }
        let link = UdpLink::bind(&cfg.link).map_err(|source| RtError::Link {
            addr: cfg.link.listen,
            source,
        })?;
        let counters = Arc::new(LinkCounters::default());
        // A robot silent for the safe state's sample age has been lost; the
        // next state it sends may start its numbers again.
        let gap_ns = cfg.safety.max_sample_age * (cfg.grid.tick_period * 1e9).round() as u64;
        let mut thread = LinkThread {
            link,
            sequencer: Sequencer::new(gap_ns),
            peer: None,
            timeout_ns: cfg.link.timeout_ns,
            counters: counters.clone(),
        };
        let period_ns = (cfg.grid.tick_period * 1e9).round() as u64;
        let Some((first, phase_ns)) = thread.first_state(stop, end_ns, period_ns) else {
            return Ok(None);
        };
        Ok(Some(Source::Link {
            thread: Box::new(thread),
            first,
            phase_ns,
            counters,
        }))
    }

    /// Tick 0, [`START_DELAY_NS`] or a little more from now: for the link,
    /// on the phase at which the robot's states arrive, so that each arrives
    /// at a plant deadline and is used at the fast-loop tick half a period
    /// later (the most jitter either way it can take).
    fn epoch_ns(&self, period_ns: u64) -> u64 {
        let earliest = clock::now_ns() + START_DELAY_NS;
        match self {
            Source::Plant(_) => earliest,
            Source::Link { phase_ns, .. } => {
                earliest + (phase_ns + period_ns - earliest % period_ns) % period_ns
            }
        }
    }

    fn link_counters(&self) -> Option<Arc<LinkCounters>> {
        match self {
            Source::Plant(_) => None,
            Source::Link { counters, .. } => Some(counters.clone()),
        }
    }
}
