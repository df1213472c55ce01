//! Every default of the configuration file, in one place: the raw structs
//! take them from here, and [`table`] lists them as the README's key table
//! shows them (a test compares the two).

/// `model.kind` when `[model]` is absent.
pub const MODEL_KIND: &str = "double_integrator";
/// `plant.substeps`: RK4 steps per tick.
pub const SUBSTEPS: u32 = 1;
/// `disturbance.kind` when `[disturbance]` is absent.
pub const DISTURBANCE_KIND: &str = "none";
/// `disturbance.amplitude` for `kind = "paper"`.
pub const PAPER_AMPLITUDE: f64 = 0.5;
/// `disturbance.phase` for `kind = "sine"`, rad.
pub const SINE_PHASE: f64 = 0.0;
/// `disturbance.seed` for `kind = "gust"`.
pub const GUST_SEED: u64 = 0;
/// `control.tick`, seconds.
pub const TICK: f64 = 0.001;
/// `control.max_consecutive_misses`.
pub const MAX_CONSECUTIVE_MISSES: u32 = 3;
/// `simulation.duration`, seconds.
pub const DURATION: f64 = 20.0;
/// `simulation.plan_delay_ticks`.
pub const PLAN_DELAY_TICKS: u64 = 0;
/// `realtime.pin`.
pub const PIN: bool = true;
/// `realtime.fast_core`.
pub const FAST_CORE: usize = 1;
/// `realtime.plant_core`.
pub const PLANT_CORE: usize = 1;
/// `realtime.optimizer_core` (the reporter shares it).
pub const OPTIMIZER_CORE: usize = 0;
/// `realtime.fast_priority` (SCHED_FIFO).
pub const FAST_PRIORITY: i32 = 80;
/// `realtime.plant_priority` (SCHED_FIFO).
pub const PLANT_PRIORITY: i32 = 70;
/// `realtime.optimizer_priority` (0: the normal scheduler).
pub const OPTIMIZER_PRIORITY: i32 = 0;
/// `realtime.mlockall`.
pub const MLOCKALL: bool = false;
/// `realtime.spin_us`.
pub const SPIN_US: f64 = 0.0;
/// `realtime.timer_slack_ns` (0 leaves the thread's slack as it is).
pub const TIMER_SLACK_NS: u64 = 1;
/// `faults.*_ms`, `faults.*_rate`, `faults.spike_every`, `faults.start`.
pub const NO_FAULT: f64 = 0.0;
/// `faults.stop`, seconds: faults never stop.
pub const FAULTS_STOP: f64 = f64::INFINITY;
/// `faults.seed`.
pub const FAULTS_SEED: u64 = 1;
/// `report.summary_interval`, seconds.
pub const SUMMARY_INTERVAL: f64 = 10.0;
/// `report.log_level`.
pub const LOG_LEVEL: &str = "info";
/// `safety.max_sample_age`, seconds.
pub const MAX_SAMPLE_AGE: f64 = 0.01;
/// `safety.hold`, seconds: the last input held in the safe state.
pub const SAFE_HOLD: f64 = 0.02;
/// `safety.recovery`, seconds of fresh samples to leave the safe state.
pub const SAFE_RECOVERY: f64 = 0.01;
/// `safety.max_state`: the envelope of the measured state's norm.
pub const MAX_STATE: f64 = 10_000.0;
/// `link.listen`: loopback only.
pub const LINK_LISTEN: &str = "127.0.0.1:7600";
/// `link.allow`: loopback only.
pub const LINK_ALLOW: [&str; 2] = ["127.0.0.1", "::1"];
/// `link.timeout`, seconds.
pub const LINK_TIMEOUT: f64 = 0.02;

/// (key, default) as the README's key table writes them, for every key that
/// has a default; formatted from the constants above.
pub fn table() -> Vec<(&'static str, String)> {
    let code = |s: &str| format!("`{s}`");
    vec![
        ("model.kind", code(MODEL_KIND)),
        ("plant.substeps", SUBSTEPS.to_string()),
        ("disturbance.kind", code(DISTURBANCE_KIND)),
        ("control.tick", TICK.to_string()),
        (
            "control.max_consecutive_misses",
            MAX_CONSECUTIVE_MISSES.to_string(),
        ),
        ("simulation.duration", DURATION.to_string()),
        ("simulation.plan_delay_ticks", PLAN_DELAY_TICKS.to_string()),
        ("realtime.pin", PIN.to_string()),
        ("realtime.fast_core", FAST_CORE.to_string()),
        ("realtime.plant_core", PLANT_CORE.to_string()),
        ("realtime.optimizer_core", OPTIMIZER_CORE.to_string()),
        ("realtime.fast_priority", FAST_PRIORITY.to_string()),
        ("realtime.plant_priority", PLANT_PRIORITY.to_string()),
        (
            "realtime.optimizer_priority",
            OPTIMIZER_PRIORITY.to_string(),
        ),
        ("realtime.mlockall", MLOCKALL.to_string()),
        ("realtime.spin_us", SPIN_US.to_string()),
        ("realtime.timer_slack_ns", TIMER_SLACK_NS.to_string()),
        ("faults.solver_delay_ms", NO_FAULT.to_string()),
        ("faults.solver_jitter_ms", NO_FAULT.to_string()),
        ("faults.spike_every", NO_FAULT.to_string()),
        ("faults.spike_ms", NO_FAULT.to_string()),
        ("faults.failure_rate", NO_FAULT.to_string()),
        ("faults.nan_rate", NO_FAULT.to_string()),
        ("faults.sensor_dropout_rate", NO_FAULT.to_string()),
        ("faults.fast_stall_ms", NO_FAULT.to_string()),
        ("faults.start", NO_FAULT.to_string()),
        (
            "faults.stop",
            if FAULTS_STOP.is_infinite() {
                "∞".into()
            } else {
                FAULTS_STOP.to_string()
            },
        ),
        ("faults.seed", FAULTS_SEED.to_string()),
        ("report.summary_interval", SUMMARY_INTERVAL.to_string()),
        ("report.log_level", code(LOG_LEVEL)),
        ("safety.max_sample_age", MAX_SAMPLE_AGE.to_string()),
        ("safety.hold", SAFE_HOLD.to_string()),
        ("safety.recovery", SAFE_RECOVERY.to_string()),
        ("safety.max_state", MAX_STATE.to_string()),
        ("link.listen", code(LINK_LISTEN)),
        (
            "link.allow",
            code(&format!("{:?}", LINK_ALLOW).replace(' ', "")),
        ),
        ("link.timeout", LINK_TIMEOUT.to_string()),
    ]
}
