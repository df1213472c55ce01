//! The keys only the daemon (`run`) reads: thread placement, injected
//! faults, reports, the safe state, the link and the service.

/// `[realtime]`: each feature the OS refuses degrades to one warning.
pub mod realtime {
    use super::super::{Absent::*, Key, Range::*};

    /// `realtime.pin`.
    pub const PIN: Key<bool> = Key {
        name: "realtime.pin",
        default: Is(true),
        range: Any,
        doc: "pin the threads to the cores below (refused: one warning)",
    };
    /// `realtime.fast_core`.
    pub const FAST_CORE: Key<usize> = Key {
        name: "realtime.fast_core",
        default: Is(1),
        range: Any,
        doc: "core of the fast-loop thread",
    };
    /// `realtime.plant_core`.
    pub const PLANT_CORE: Key<usize> = Key {
        name: "realtime.plant_core",
        default: Is(1),
        range: Any,
        doc: "core of the plant (or link) thread",
    };
    /// `realtime.optimizer_core`.
    pub const OPTIMIZER_CORE: Key<usize> = Key {
        name: "realtime.optimizer_core",
        default: Is(0),
        range: Any,
        doc: "core of the optimizer thread (the reporter shares it)",
    };
    /// `realtime.fast_priority`.
    pub const FAST_PRIORITY: Key<i32> = Key {
        name: "realtime.fast_priority",
        default: Is(80),
        range: Priority,
        doc: "SCHED_FIFO priority of the fast loop, 0 = normal scheduler (refused: one warning)",
    };
    /// `realtime.plant_priority`.
    pub const PLANT_PRIORITY: Key<i32> = Key {
        name: "realtime.plant_priority",
        default: Is(70),
        range: Priority,
        doc: "SCHED_FIFO priority of the plant thread, 0 = normal scheduler (refused: one warning)",
    };
    /// `realtime.optimizer_priority`.
    pub const OPTIMIZER_PRIORITY: Key<i32> = Key {
        name: "realtime.optimizer_priority",
        default: Is(0),
        range: Priority,
        doc: "SCHED_FIFO priority of the optimizer, 0 = normal scheduler (refused: one warning)",
    };
    /// `realtime.mlockall`.
    pub const MLOCKALL: Key<bool> = Key {
        name: "realtime.mlockall",
        default: Is(false),
        range: Any,
        doc: "lock all memory against page faults (refused: one warning)",
    };
    /// `realtime.spin_us`.
    pub const SPIN_US: Key<f64> = Key {
        name: "realtime.spin_us",
        default: Is(0.0),
        range: BelowTick,
        doc: "busy-wait this many µs before each deadline instead of sleeping through it",
    };
    /// `realtime.timer_slack_ns`.
    pub const TIMER_SLACK_NS: Key<u64> = Key {
        name: "realtime.timer_slack_ns",
        default: Is(1),
        range: Any,
        doc: "timer slack of the timed threads in ns (0 leaves it as it is)",
    };
}

/// `[faults]`: injected by `run` only, active for t in [start, stop).
pub mod faults {
    use super::super::{Absent::*, Key, Range::*};
    use crate::config::limits::MAX_FAULT_MS as MAX;

    /// `faults.solver_delay_ms`.
    pub const SOLVER_DELAY_MS: Key<f64> = Key {
        name: "faults.solver_delay_ms",
        default: Is(0.0),
        range: Between(0.0, MAX, " ms"),
        doc: "fixed extra solver time (`run` only, like every fault)",
    };
    /// `faults.solver_jitter_ms`.
    pub const SOLVER_JITTER_MS: Key<f64> = Key {
        name: "faults.solver_jitter_ms",
        default: Is(0.0),
        range: Between(0.0, MAX, " ms"),
        doc: "extra solver time drawn uniformly in [0, jitter]",
    };
    /// `faults.spike_every`.
    pub const SPIKE_EVERY: Key<u64> = Key {
        name: "faults.spike_every",
        default: Is(0),
        range: Any,
        doc: "every n-th solve takes `spike_ms` longer (0: never)",
    };
    /// `faults.spike_ms`.
    pub const SPIKE_MS: Key<f64> = Key {
        name: "faults.spike_ms",
        default: Is(0.0),
        range: Between(0.0, MAX, " ms"),
        doc: "extra solver time of a spike",
    };
    /// `faults.failure_rate`.
    pub const FAILURE_RATE: Key<f64> = Key {
        name: "faults.failure_rate",
        default: Is(0.0),
        range: Probability,
        doc: "probability of a failed solve",
    };
    /// `faults.nan_rate`.
    pub const NAN_RATE: Key<f64> = Key {
        name: "faults.nan_rate",
        default: Is(0.0),
        range: Probability,
        doc: "probability of a NaN in a published plan",
    };
    /// `faults.sensor_dropout_rate`.
    pub const SENSOR_DROPOUT_RATE: Key<f64> = Key {
        name: "faults.sensor_dropout_rate",
        default: Is(0.0),
        range: Probability,
        doc: "probability of a lost plant sample (the in-process plant's; refused with an external plant, whose samples are never dropped here)",
    };
    /// `faults.fast_stall_ms`.
    pub const FAST_STALL_MS: Key<f64> = Key {
        name: "faults.fast_stall_ms",
        default: Is(0.0),
        range: Between(0.0, MAX, " ms"),
        doc: "once, at `faults.start`, the fast thread stalls this long (a test of liveness checks: the systemd watchdog pauses; 1 s or more stops the daemon)",
    };
    /// `faults.start`.
    pub const START: Key<f64> = Key {
        name: "faults.start",
        default: Is(0.0),
        range: NonNegative(" of seconds"),
        doc: "seconds: when faults start",
    };
    /// `faults.stop`.
    pub const STOP: Key<f64> = Key {
        name: "faults.stop",
        default: Is(f64::INFINITY),
        range: Any,
        doc: "seconds: when faults stop, not before `faults.start`",
    };
    /// `faults.seed`.
    pub const SEED: Key<u64> = Key {
        name: "faults.seed",
        default: Is(1),
        range: Any,
        doc: "seed of the fault draws",
    };
}

/// `[report]`.
pub mod report {
    use super::super::{Absent::*, Key, Range::*};
    use crate::config::limits::SUMMARY_INTERVAL as RANGE;

    /// `report.summary_interval`.
    pub const SUMMARY_INTERVAL: Key<f64> = Key {
        name: "report.summary_interval",
        default: Is(10.0),
        range: Between(RANGE.0, RANGE.1, " s"),
        doc: "seconds between periodic summaries",
    };
    /// `report.log_level`.
    pub const LOG_LEVEL: Key<&str> = Key {
        name: "report.log_level",
        default: Is("info"),
        range: Any,
        doc: "which log events are written: a `tracing` filter (`info`, `debug`, `rhcd=debug,warn`); `RUST_LOG`, when set, replaces it at start-up",
    };
}

/// `[safety]`: when the fast loop trips into its safe state, and for how long.
pub mod safety {
    use super::super::{Absent::*, Key, Range::*};
    use crate::config::limits::MAX_SAFETY_TIME as MAX;

    /// `safety.max_sample_age`.
    pub const MAX_SAMPLE_AGE: Key<f64> = Key {
        name: "safety.max_sample_age",
        default: Chosen("0.01 or 3 periods of the state rate when longer"),
        range: Ticks(1.0, MAX),
        doc: "seconds, converted to n = round(s / `control.tick`) ticks (to the nearest whole tick: 10 at the default 1 ms tick, 2 at 5 ms): more than n fast-loop ticks run in a row without a new plant sample trip the safe state. Left out: 0.01 s, or 3 periods of `plant.state_rate` (`ros2.state_rate`) when that is longer (60 ms at 50 Hz); one shorter than a period of the declared rate is refused",
    };
    /// `safety.hold`.
    pub const HOLD: Key<f64> = Key {
        name: "safety.hold",
        default: Is(0.02),
        range: Ticks(0.0, MAX),
        doc: "seconds the last finite input is held in the safe state (rounded to the nearest whole tick), then u = 0",
    };
    /// `safety.recovery`.
    pub const RECOVERY: Key<f64> = Key {
        name: "safety.recovery",
        default: Is(0.01),
        range: Ticks(1.0, MAX),
        doc: "seconds of fresh samples that end the safe state (rounded to the nearest whole tick)",
    };
    /// `safety.max_state`.
    pub const MAX_STATE: Key<f64> = Key {
        name: "safety.max_state",
        default: Is(10_000.0),
        range: Positive(""),
        doc: "the envelope: a measured state whose positions and speeds (the controller's states but its angles, in rad) have a norm above it stops the run; the initial state must lie inside, every set point inside by a margin of 10 %",
    };
}

/// `[link]`: the UDP link to an external plant.
pub mod link {
    use super::super::{Absent::*, Key, Range::*};
    use crate::config::limits::MAX_SAFETY_TIME;

    /// `link.listen`.
    pub const LISTEN: Key<&str> = Key {
        name: "link.listen",
        default: Is("127.0.0.1:7600"),
        range: Any,
        doc: "the daemon's UDP address `host:port` (numeric host) for an external plant",
    };
    /// `link.allow`.
    pub const ALLOW: Key<&[&str]> = Key {
        name: "link.allow",
        default: Is(&["127.0.0.1", "::1"]),
        range: Any,
        doc: "source IP addresses whose datagrams are accepted; others are dropped and counted",
    };
    /// `link.timeout`.
    pub const TIMEOUT: Key<f64> = Key {
        name: "link.timeout",
        default: Chosen("0.02 or 3 periods of the state rate when longer"),
        range: Ticks(1.0, MAX_SAFETY_TIME),
        doc: "s; sent with every input: the robot zeroes its actuators when no input has arrived for this long, and refuses an input answering a state older than this. Left out: 0.02 s, or 3 periods of `plant.state_rate` when that is longer (60 ms at 50 Hz: an input answers a state up to a period old)",
    };
    /// `link.key_file`.
    pub const KEY_FILE: Key<&str> = Key {
        name: "link.key_file",
        default: Unset,
        range: Any,
        doc: "a file whose bytes (16 to 4096) are a key shared with the robot: every datagram is then signed (HMAC-SHA256) and one without the key's MAC is refused. A relative path is from the config file's directory; a regular file only its owner may read (mode 0600), else refused; read again on reload ([protocol.md](protocol.md#the-shared-key))",
    };
}

/// `[service]`.
pub mod service {
    use super::super::{Absent::*, Key, Range::*};

    /// `service.control_socket`.
    pub const CONTROL_SOCKET: Key<&str> = Key {
        name: "service.control_socket",
        default: Unset,
        range: Any,
        doc: "path of the control socket (`rhcd ctl`; at most 107 bytes)",
    };
}
