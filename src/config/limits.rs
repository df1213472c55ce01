//! Caps on what a valid configuration may ask for. Each is checked on the
//! derived quantity it protects (a period in ns, a buffer size, a count of
//! ticks), so that a value that parses but would overflow, exhaust memory or
//! hang is refused with one line before anything runs.

/// Shortest tick period, s: the daemon cannot keep a faster fast loop on a
/// stock kernel (at 1 µs it missed 95 % of its periods here).
pub const MIN_TICK: f64 = 50e-6;
/// Longest tick period, s: stopping waits up to one tick.
pub const MAX_TICK: f64 = 0.1;
/// Longest `ocp.horizon`, s: twenty times the paper's 5 s. A horizon is
/// re-planned every h ≤ T on a fast loop of at most 0.1 s a tick, and no
/// plant such a loop controls needs a plan minutes ahead; a horizon written
/// in milliseconds, on the other hand (500 for 0.5 s, 5000 for 5 s), lands
/// beyond it unless it was under 0.1 s. A bound on grid steps would not
/// catch it: a file written all in milliseconds (T = 5000, Δ = 50) has the
/// paper's 100 steps. The memory cap below bounds T/Δ separately.
pub const MAX_HORIZON: f64 = 100.0;
/// Longest `ocp.step`, s: a tenth of [`MAX_HORIZON`] (and Δ ≤ T besides),
/// so that 50 for a 50 ms step is refused as milliseconds.
pub const MAX_GRID_STEP: f64 = 10.0;
/// Memory the plan buffers may take, bytes (plans in flight, the optimizer's
/// history and the solver's work arrays).
pub const MAX_PLAN_MEMORY: usize = 256 << 20;
/// f64 values held per grid step by one plan of the largest controller
/// (NX = 5, NU = 2): x, λ, u, K, A, B, S and the two tangents.
const VALUES_PER_STEP: usize = 5 + 5 + 2 + 10 + 25 + 10 + 25 + 10;
/// Plan-sized buffers alive at once: five in the daemon's pool, the fast
/// loop's, two in the optimizer's history, and the solver's work arrays.
/// (horizon 1000 s at Δ = 1 ms peaked at 4.5 GB before this cap: 4.5 kB a
/// step; this estimate gives 5.9 kB.)
const PLAN_COPIES: usize = 8;
/// Longest `simulation.duration` in ticks (about 116 days at 1 ms): a bound
/// on how long a `simulate` may run, whose memory does not grow with it.
pub const MAX_SIMULATION_TICKS: u64 = 10_000_000_000;
/// Longest run whose every row is kept in memory (`figures`), in ticks: at
/// most 14 columns of 8 bytes a tick, about 1.1 GB.
pub const MAX_TRACE_TICKS: u64 = 10_000_000;
/// Longest `run --duration`, s (about three years).
pub const MAX_RUN_DURATION: f64 = 1e8;
/// Most RK4 steps of the plant per tick.
pub const MAX_SUBSTEPS: u32 = 1_000;
/// Shortest and longest `report.summary_interval`, s.
pub const SUMMARY_INTERVAL: (f64, f64) = (0.1, 86_400.0);
/// Longest injected solver delay, ms (one hour).
pub const MAX_FAULT_MS: f64 = 3.6e6;
/// Largest disturbance: `disturbance.amplitude`, `accel`, `std`, m/s².
pub const MAX_DISTURBANCE: f64 = 1e6;
/// Range of the unicycle's mass (kg), inertia (kg m²) and L_a (m): a mass of
/// 1e300 validated and then needed inputs so large that the closed-loop cost
/// overflowed to inf.
pub const UNICYCLE_PARAMETER: (f64, f64) = (1e-6, 1e6);
/// Largest angle of an initial state (`plant.theta0`, a named model's
/// state in rad), rad: a hundred turns and more is a typo (1e300 passed and
/// left nothing of sin θ but rounding).
pub const MAX_ANGLE: f64 = 1_000.0;
/// Longest `safety.*` time, s.
pub const MAX_SAFETY_TIME: f64 = 10.0;

/// `plant.state_rate` and `ros2.state_rate`, Hz: three periods of the
/// slowest fit in [`MAX_SAFETY_TIME`]; the fastest is far above any tick.
pub const STATE_RATE_HZ: (f64, f64) = (1.0, 100_000.0);

/// A sample is stale once older than this many periods of the state rate:
/// one late or lost state is a robot's jitter, three in a row a robot in
/// trouble.
pub const STALE_PERIODS: f64 = 3.0;
/// Largest configuration file, bytes.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;
/// Longest `service.control_socket`, bytes (`sun_path` holds 108 with its NUL).
pub const MAX_SOCKET_PATH: usize = 107;
/// Longest line of the control socket, bytes.
pub const MAX_COMMAND_BYTES: usize = 64 << 10;
/// Longest value echoed in an error message, characters.
pub const MAX_ECHO_CHARS: usize = 80;
/// Largest `ros2.domain_id`: DDS maps domain d to UDP ports 7400 + 250·d
/// and up, which leave the 16-bit port range above 232.
pub const MAX_ROS2_DOMAIN_ID: i32 = 232;
/// Deepest keep-last history of a ROS 2 topic (`ros2.*_depth`): the daemon
/// wants the newest message; a deeper queue only holds stale ones.
pub const MAX_ROS2_DEPTH: u32 = 1000;
/// Longest ROS 2 topic name with its namespace, characters: ROS 2's limit
/// (255 less the 8 its DDS layer adds).
pub const MAX_ROS2_TOPIC: usize = 247;
/// Longest ROS 2 node name, frame id or joint name, characters.
pub const MAX_ROS2_NAME: usize = 255;

/// `--duration` of a wall-clock run (`run`, `plant`): a positive number of
/// seconds, at most [`MAX_RUN_DURATION`].
pub fn run_duration(d: Option<f64>) -> Result<Option<f64>, super::ConfigError> {
    match d {
        Some(d) if !(d > 0.0 && d <= MAX_RUN_DURATION) => Err(super::ConfigError::Invalid {
            key: "--duration".into(),
            value: super::echo(d.to_string()),
            reason: format!("must be a positive number of seconds, at most {MAX_RUN_DURATION:e}"),
        }),
        d => Ok(d),
    }
}

/// The memory the plan buffers of a horizon of `steps` grid steps take, bytes.
pub fn plan_memory(steps: usize) -> usize {
    steps
        .saturating_add(1)
        .saturating_mul(VALUES_PER_STEP * 8 * PLAN_COPIES)
}
