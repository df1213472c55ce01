//! The daemon's statistics: fixed-bound histograms and the summary a user reads.

use crate::control::TripCause;
use hdrhistogram::Histogram;

/// Values above this (10 s, in ns) are recorded as this.
const HIGH_NS: u64 = 10_000_000_000;

/// A histogram of durations in ns with fixed bounds: it never resizes, so
/// recording never allocates; out-of-range values saturate.
pub struct Durations(Histogram<u64>);

impl Durations {
    /// An empty histogram (1 ns … 10 s, 3 significant digits).
    pub fn new() -> Self {
        Self(Histogram::new_with_bounds(1, HIGH_NS, 3).expect("valid bounds"))
    }
    /// Records `ns` (clamped to the bounds).
    pub fn record(&mut self, ns: u64) {
        self.0.saturating_record(ns.clamp(1, HIGH_NS));
    }
    /// The `q` quantile in µs (0 when empty).
    pub fn quantile_us(&self, q: f64) -> f64 {
        if self.0.is_empty() {
            0.0
        } else {
            self.0.value_at_quantile(q) as f64 / 1e3
        }
    }
    /// The largest value in µs (0 when empty).
    pub fn max_us(&self) -> f64 {
        if self.0.is_empty() {
            0.0
        } else {
            self.0.max() as f64 / 1e3
        }
    }
}

impl Default for Durations {
    fn default() -> Self {
        Self::new()
    }
}

/// What the daemon reports, periodically and at shutdown.
///
/// Each field is logged under its own name by [`Summary::emit`], after the
/// [`verdict`](super::verdict) and in groups (timing, planner, tracking,
/// safety, link, process); docs/daemon.md's summary table documents each.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Summary {
    // Timing.
    /// Seconds since start.
    pub elapsed_s: f64,
    /// Fast-loop ticks run.
    pub cycles: u64,
    /// The controller's time t of the latest tick recorded, s (ticks skipped
    /// on late wake-ups included, unlike `cycles`): the daemon's clock, as
    /// the record's `t`.
    pub t_s: f64,
    /// The fast loop's period, µs (what the latency is judged against).
    pub tick_period_us: f64,
    /// Interval boundaries at which the due plan had not arrived, the
    /// safe state's apart.
    pub deadline_misses: u64,
    /// Interval boundaries passed in the safe state or before the first
    /// plan after it, when plans are held back: the trip's, not the solver's.
    pub safe_state_misses: u64,
    /// Intervals that were due a plan.
    pub intervals_due: u64,
    /// The longest run of boundaries without a new plan.
    pub max_consecutive_misses: u32,
    /// Plans adopted after their start.
    pub late_adoptions: u64,
    /// Times the terminal law took over.
    pub fallbacks: u64,
    /// Periods the fast loop skipped because it woke too late.
    pub missed_periods: u64,
    /// Ticks whose sample was stale: no new one for more than 3 periods of
    /// the state rate (`plant.state_rate`, `ros2.state_rate`; one tick when
    /// not declared).
    pub stale_samples: u64,
    /// New samples per second of the ticks run and skipped: the state rate
    /// as measured, what `plant.state_rate` (`ros2.state_rate`) declares.
    pub state_rate_hz: f64,
    /// Fast-loop wake-up time minus its absolute deadline (what cyclictest
    /// measures), median, µs.
    pub loop_latency_p50_us: f64,
    /// Wake-up latency, 99th percentile, µs.
    pub loop_latency_p99_us: f64,
    /// Wake-up latency, 99.9th percentile, µs.
    pub loop_latency_p999_us: f64,
    /// Wake-up latency, largest, µs.
    pub loop_latency_max_us: f64,
    /// From wake-up to the input written, 99th percentile, µs.
    pub loop_exec_p99_us: f64,
    /// From wake-up to the input written, largest, µs.
    pub loop_exec_max_us: f64,
    // Planner.
    /// Failed solves (a cold solve stopped at its deadline short of a KKT
    /// point among them) plus plans rejected as invalid by the fast loop.
    pub solver_failures: u64,
    /// From taking a request to publishing its plan (prediction, solve,
    /// sweep; injected delay included), median, µs.
    pub solve_time_p50_us: f64,
    /// Solve time, 99th percentile, µs.
    pub solve_time_p99_us: f64,
    /// Solve time, largest, µs.
    pub solve_time_max_us: f64,
    /// The cold solve of the first plan's problem, made before tick 0 so
    /// that the first plan is a warm solve (0 when it failed), µs.
    pub first_solve_us: f64,
    /// Its iterations (every start of a multi-start).
    pub first_solve_iterations: u64,
    /// From publishing a plan to its adoption, median, µs (≈ h − solve time
    /// when on time).
    pub plan_age_p50_us: f64,
    /// Plan age at adoption, largest, µs.
    pub plan_age_max_us: f64,
    /// The largest |δx₀| at adoption.
    pub pred_error_max: f64,
    /// Plans adopted whose solve had not converged (stopped at the deadline
    /// with the best iterate, or short of the KKT tolerance).
    pub unconverged_plans: u64,
    /// The largest KKT residual of an adopted plan (0 for a direct solver).
    pub max_kkt_residual: f64,
    /// The largest crossing of the state bounds by a sample, in the state's
    /// units (0 without state bounds).
    pub max_state_crossing: f64,
    /// The largest value g > 0 of a declared path constraint at a sample
    /// and its input (0 without constraints).
    pub max_constraint_crossing: f64,
    /// The disturbance estimate d̂ on the first disturbed state's
    /// derivative (0 without `[estimator]`).
    pub disturbance_estimate_0: f64,
    /// d̂ on the second disturbed state's derivative.
    pub disturbance_estimate_1: f64,
    /// The RMS of the innovations the estimator took, on the disturbed
    /// states (0 without `[estimator]`).
    pub innovation_rms: f64,
    // Tracking.
    /// The set point in force: what the fast loop regulated to at the latest
    /// tick recorded (the record's `r_x`), x.
    pub r_x: f64,
    /// The set point in force, y (the record's `r_y`).
    pub r_y: f64,
    /// ∫ ℓ(t, x, u) dt over the recorded ticks ((x − r)ᵀQ(x − r) + uᵀRu for the paper).
    pub cost: f64,
    /// Proposition 1's (b·h)², b the largest disturbance norm seen.
    pub b_h_squared: f64,
    /// The largest integrand ℓ(t, x, u) seen: bounded when tracking holds.
    pub max_stage_cost: f64,
    /// The tracking error over the recorded ticks, RMS: the distance in the
    /// plane between the regulated point and r(t) at the same tick, m.
    pub tracking_error_rms: f64,
    /// The tracking error's largest value, m.
    pub tracking_error_max: f64,
    // Safety.
    /// Inputs applied that were not finite (must stay 0).
    pub non_finite_inputs: u64,
    /// Times the fast loop entered its safe state (or a fatal cause came on
    /// top), plus a thread found dead by the supervisor.
    pub safety_trips: u64,
    /// The cause of the latest trip, logged as `last_trip_cause` (`none`,
    /// `stale_sample`, `non_finite_state`, `state_out_of_envelope`,
    /// `non_finite_input`, `dead_thread`, `stalled_thread`).
    #[serde(rename = "last_trip_cause", serialize_with = "trip_name")]
    pub last_trip: Option<TripCause>,
    /// Ticks spent in the safe state.
    pub safe_ticks: u64,
    /// The controller's t at which the safe state in force was entered, s;
    /// None outside it. Not a field itself: the verdict tells it.
    #[serde(skip)]
    pub safe_since_s: Option<f64>,
    /// The trips that recovered (the safe state left for the terminal law).
    /// Not a field itself: the verdict tells it.
    #[serde(skip)]
    pub recovered_trips: u64,
    /// The key that declares an external robot's state rate
    /// (`plant.state_rate`, `ros2.state_rate`) when it is not declared;
    /// None when it is, or the plant runs in process. Not a field itself:
    /// the verdict suggests it with the rate measured.
    #[serde(skip)]
    pub rate_key: Option<&'static str>,
    // Link.
    /// The link the run has, which decides the link fields it shows (not a
    /// field itself: the log and `ctl stats` leave out the fields of a link
    /// the run does not have, which would only be zeros).
    #[serde(skip)]
    pub link: Link,
    /// External plant only: times the link was lost (no fresh state for
    /// `safety.max_sample_age`: a safe-state trip).
    pub link_losses: u64,
    /// External plant only: datagrams refused (size, magic, version, flags,
    /// a non-finite number, a source not in `link.allow`).
    pub rejected_datagrams: u64,
    /// External plant only: valid states not newer than the newest accepted.
    pub out_of_order: u64,
    /// External plant only: inputs that could not be sent.
    pub link_send_errors: u64,
    /// External plant only: the robot's round trip (state sent → the input
    /// answering it received), median, µs.
    pub link_rtt_p50_us: f64,
    /// The robot's round trip, 99th percentile, µs.
    pub link_rtt_p99_us: f64,
    /// ROS 2 link only: states accepted.
    pub ros2_messages_in: u64,
    /// ROS 2 link only: states and goals refused (wrong frame, a
    /// non-finite or absurd number, a degenerate quaternion, missing joints,
    /// a stamp not above the newest, another publisher, undecodable).
    pub ros2_rejected: u64,
    /// ROS 2 link only: goals replaced by a newer one before they were
    /// tried (goals are tried one at a time, at most one per sampling
    /// period; the newest waiting one wins).
    pub ros2_goals_superseded: u64,
    /// ROS 2 link only: from a state's arrival to the publication of the
    /// command computed from it, median, µs.
    pub ros2_round_trip_p50_us: f64,
    /// The same, 99th percentile, µs.
    pub ros2_round_trip_p99_us: f64,
    // Process.
    /// Resident memory, KiB.
    pub rss_kib: u64,
    /// Peak resident memory so far (start-up included), KiB.
    pub rss_peak_kib: u64,
    /// Records the reporter had no room for.
    pub dropped_reports: u64,
    /// Writes to `--record` that failed (recording stops at the first).
    pub record_errors: u64,
}

/// The robot's link, if any: what a summary's link fields are about.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Link {
    /// The plant runs in process: no link fields.
    #[default]
    None,
    /// `plant.kind = "external"`, over UDP.
    Udp,
    /// `plant.kind = "ros2"`.
    Ros2,
}

/// A trip cause by its logged name (`none` for none).
fn trip_name<S: serde::Serializer>(cause: &Option<TripCause>, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(cause.map_or("none", TripCause::name))
}
