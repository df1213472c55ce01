//! What passes between the daemon's threads, and the flags and counters they
//! share: every type one thread writes and another reads is here, none in a
//! thread's file. What moves through a ring is `Copy` or a recycled
//! `Box<Plan>`, so moving it never allocates; the changes from the control
//! socket and reloads go through channels and triple buffers off the timed
//! paths.

use super::stats::{Durations, Summary};
use crate::config::FaultSpec;
use crate::control::{LoopStats, Reference, SafetyConfig, TripCause};
use crossbeam_channel::Sender;
use nalgebra::SVector;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64};

/// Room for the plant's own states and actuators in a sample.
pub const OWN_MAX: usize = 8;

/// A timestamped plant sample (plant → fast loop, through a triple buffer).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const NX: usize> {
    /// The plant tick the sample is from: it holds x(tick · period) (for an
    /// external plant, the daemon's tick when the state arrived).
    pub tick: u64,
    /// Tells samples apart: a sample with another `seq` than the previous
    /// tick's is new (the plant's tick; an external robot's sequence number).
    pub seq: u64,
    /// The robot's timestamp of the state, echoed in the input that answers
    /// it (0 for the in-process plant).
    pub stamp_ns: u64,
    /// The state in controller coordinates.
    pub x: SVector<f64, NX>,
    /// The plant's own states, then the actuators of its last step.
    pub own: [f64; OWN_MAX],
    /// How many of `own` are used.
    pub own_len: usize,
    /// The largest disturbance norm the plant has seen so far.
    pub max_disturbance: f64,
}

/// Counters of the fast thread beyond the control component's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ThreadStats {
    /// Periods skipped because the thread woke after the next deadline.
    pub missed_periods: u64,
    /// Ticks whose newest sample was stale: more than a few periods of the
    /// state rate old ([`crate::control::FastLoop::sample_is_stale`]).
    pub stale_samples: u64,
    /// Ticks that found a new sample.
    pub new_samples: u64,
    /// Requests the optimizer had no room for.
    pub dropped_requests: u64,
}

/// One fast-loop tick, for statistics and `--record`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickRecord<const NX: usize, const NU: usize> {
    /// The tick.
    pub tick: u64,
    /// Wake-up time minus the deadline, ns (what cyclictest measures).
    pub latency_ns: u64,
    /// Time from wake-up to the input being written, ns.
    pub exec_ns: u64,
    /// Age of the plan adopted at this tick (now − published), ns; 0: none adopted.
    pub plan_age_ns: u64,
    /// The measured state used.
    pub x: SVector<f64, NX>,
    /// The input applied.
    pub u: SVector<f64, NU>,
    /// The sample's own plant values.
    pub own: [f64; OWN_MAX],
    /// How many of `own` are used.
    pub own_len: usize,
    /// The sample's largest disturbance norm so far.
    pub max_disturbance: f64,
    /// The set point (pₓ, 0, p_y, 0) regulated to at this tick.
    pub reference: nalgebra::Vector4<f64>,
}

/// Fast thread → reporter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Report<const NX: usize, const NU: usize> {
    /// Every tick.
    Tick(TickRecord<NX, NU>),
    /// Once an interval, and at the end.
    Stats(LoopStats, ThreadStats),
}

/// Optimizer thread → reporter, once a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveRecord {
    /// From taking the request to publishing (or failing), ns, injected delay included.
    pub solve_ns: u64,
    /// False when the solve failed (or a failure was injected).
    pub ok: bool,
    /// True when the plan was published after its start time.
    pub late: bool,
}

/// Fast thread → link thread, through a triple buffer: one tick's input to send.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkCommand<const NU: usize> {
    /// The fast-loop tick it is from, plus one (0: none yet).
    pub tick: u64,
    /// The input.
    pub u: SVector<f64, NU>,
    /// Tell the robot to zero its actuators.
    pub stop: bool,
    /// The robot's `seq` of the state it was computed from.
    pub answers: u64,
    /// That state's robot timestamp, echoed.
    pub stamp_ns: u64,
}

impl<const NU: usize> Default for LinkCommand<NU> {
    fn default() -> Self {
        Self {
            tick: 0,
            u: SVector::zeros(),
            stop: false,
            answers: 0,
            stamp_ns: 0,
        }
    }
}

/// Control → fast thread, through a triple buffer it reads at each interval
/// boundary: the reloaded values it uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Live {
    /// The safe state's limits.
    pub safety: SafetyConfig,
    /// The faults (the fast thread's own: the injected stall).
    pub faults: FaultSpec,
}

/// A change of the reference, applied by the optimizer thread to the plans
/// it solves from its next request on.
#[derive(Clone, Debug)]
pub enum ReferenceChange {
    /// This schedule, its first waypoint from the plan's start (boxed: it
    /// is the one large change), with the trial it must pass, if any.
    Set(Box<Reference>, Option<super::trial::Trial>),
    /// Hold the position predicted for the plan's start.
    Pause,
    /// Back to the schedule held before the pause (or set during it).
    Resume,
}

/// Control → optimizer thread.
#[derive(Clone, Debug)]
pub enum OptimizerCommand {
    /// The reference.
    Reference(ReferenceChange),
    /// The injected solver faults.
    Faults(FaultSpec),
}

/// Control → reporter.
#[derive(Debug)]
pub enum ReporterCommand {
    /// Send the current summary back.
    Summary(Sender<Summary>),
    /// Seconds between periodic summaries from now on.
    Interval(f64),
    /// Send back the newest tick's measured state and set point (None
    /// before the first tick): what a reload's new envelope must hold.
    Now(Sender<Option<(Vec<f64>, [f64; 2])>>),
}

/// The fast loop's progress, beyond its tick, in atomics it only stores:
/// what tells a live controller from a hung one (read by the supervisor's
/// notifier).
#[derive(Debug, Default)]
pub struct Progress {
    /// Ticks that found a new sample.
    pub new_samples: AtomicU64,
    /// Plans adopted.
    pub adoptions: AtomicU64,
    /// The loop is stopped (safe state, or waiting for a fresh plan after it).
    pub stopped: AtomicBool,
}

/// Counters of the link, written by the link thread, read by the reporter.
#[derive(Default)]
pub struct LinkCounters {
    /// Datagrams refused: wrong size, magic, version or flags, a non-finite
    /// number, or a source not in `link.allow`.
    pub rejected: AtomicU64,
    /// Valid states not newer than the newest accepted (duplicates, reordering).
    pub out_of_order: AtomicU64,
    /// Sends that failed (a full socket buffer, an unreachable address).
    pub send_errors: AtomicU64,
    /// Over UDP the robot's reported round trips (state sent → its input
    /// received); over ROS 2 the daemon's own (state arrived → the command
    /// answering it published), ns.
    pub rtt: parking_lot::Mutex<Durations>,
    /// States accepted (counted over ROS 2).
    pub messages_in: AtomicU64,
    /// ROS 2 goals replaced by a newer one before they were tried.
    pub goals_superseded: AtomicU64,
    /// The link is ROS 2: its counters are the summary's `ros2_` fields.
    pub ros2: bool,
}

/// The flags and counters of a run, made once; each component takes clones
/// of those it reads or writes.
#[derive(Default)]
pub struct Shared {
    /// The threads stop. Only the supervisor sets it: a signal is an input
    /// of the supervisor, and a thread that has ended before the supervisor
    /// looked is then never taken for a dead one.
    pub halt: Arc<AtomicBool>,
    /// The reporter stops: set once every other thread has been joined, so
    /// that it drains what they left and writes the final summary.
    pub drained: Arc<AtomicBool>,
    /// Fast thread → supervisor: a fatal safety trip.
    pub fatal: Arc<AtomicBool>,
    /// Fast thread → supervisor: the tick last run.
    pub fast_beat: Arc<AtomicU64>,
    /// Plant or link thread → supervisor: its tick last run.
    pub plant_beat: Arc<AtomicU64>,
    /// Fast thread → supervisor: new samples, plans, the stop.
    pub progress: Arc<Progress>,
    /// Fast thread → reporter: records the reporter's ring had no room for,
    /// counted beside the ring so that a full ring cannot lose its own count.
    pub dropped_reports: Arc<AtomicU64>,
    /// Supervisor → reporter: a thread died or stalled, a trip the fast loop
    /// cannot see (off the fast thread both, so a lock is fine).
    pub thread_trip: Arc<parking_lot::Mutex<Option<TripCause>>>,
}
