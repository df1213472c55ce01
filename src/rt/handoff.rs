//! What passes between the daemon's threads. Everything is `Copy` or a
//! recycled `Box<Plan>`, so moving it through a ring never allocates.

use crate::control::LoopStats;
use nalgebra::SVector;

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
    /// Ticks whose newest sample was older than the tick (sensor dropout).
    pub stale_samples: u64,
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
