//! The keys of the control problem: what is controlled, on which grid, with
//! which weights and for how long.

/// `[plant]` (and `[plant.robot]`, whose keys are a simulated plant's).
pub mod plant {
    use super::super::{Absent::*, Key, Range::*, Structured};
    use crate::config::limits::{MAX_SUBSTEPS, STATE_RATE_HZ, UNICYCLE_PARAMETER as P};

    /// `plant.robot`.
    pub const ROBOT: Key<Structured> = Key {
        name: "plant.robot",
        default: RequiredForEach(&["external", "ros2"]),
        range: Any,
        doc: "a table with the keys of a `double_integrator`, `unicycle` or named plant, saying what the robot is, over `[link]` or ROS 2 (the model takes M, J, L_a from it; `rhcd plant` and `simulate` simulate it)",
    };
    /// `plant.initial_state`.
    pub const INITIAL_STATE: Key<Structured> = Key {
        name: "plant.initial_state",
        default: Required,
        range: Any,
        doc: "x(0) in output coordinates [pₓ, ṗₓ, p_y, ṗ_y], or a named model's state (one number per state)",
    };
    /// `plant.substeps`.
    pub const SUBSTEPS: Key<u32> = Key {
        name: "plant.substeps",
        default: Is(1),
        range: Between(1.0, MAX_SUBSTEPS as f64, ""),
        doc: "RK4 steps per tick",
    };
    /// `plant.state_rate`.
    pub const STATE_RATE: Key<f64> = Key {
        name: "plant.state_rate",
        default: Unset,
        range: Between(STATE_RATE_HZ.0, STATE_RATE_HZ.1, " Hz"),
        doc: "how many states a second the plant delivers: a simulated plant then gives the fast loop a sample every 1/rate s (it predicts in between), and for a robot over `[link]` (and `rhcd plant`) it is the rate the robot sends at. A sample is stale once older than 3 periods, and `safety.max_sample_age` follows it; left out, one state a tick is assumed and the summary's `state_rate_hz` says what arrived",
    };
    /// `plant.mass`.
    pub const MASS: Key<f64> = Key {
        name: "plant.mass",
        default: RequiredFor("unicycle"),
        range: Between(P.0, P.1, " kg"),
        doc: "the unicycle's mass M",
    };
    /// `plant.inertia`.
    pub const INERTIA: Key<f64> = Key {
        name: "plant.inertia",
        default: RequiredFor("unicycle"),
        range: Between(P.0, P.1, " kg m^2"),
        doc: "the unicycle's moment of inertia J",
    };
    /// `plant.la`.
    pub const LA: Key<f64> = Key {
        name: "plant.la",
        default: RequiredFor("unicycle"),
        range: Between(P.0, P.1, " m"),
        doc: "the unicycle's L_a: the output point's distance ahead of the axle",
    };
    /// `plant.theta0`.
    pub const THETA0: Key<f64> = Key {
        name: "plant.theta0",
        default: RequiredFor("unicycle"),
        range: Between(
            -crate::config::limits::MAX_ANGLE,
            crate::config::limits::MAX_ANGLE,
            " rad",
        ),
        doc: "the unicycle's initial heading θ(0) in rad",
    };
}

/// `[disturbance]`.
pub mod disturbance {
    use super::super::{Absent::*, Key, Range::*, Structured};
    use crate::config::limits::MAX_DISTURBANCE as CAP;

    /// `disturbance.amplitude`.
    pub const AMPLITUDE: Key<f64> = Key {
        name: "disturbance.amplitude",
        default: For("paper", 0.5),
        range: Between(-CAP, CAP, " m/s^2"),
        doc: "a for `paper` and `sine` (required for `sine`)",
    };
    /// `disturbance.accel`.
    pub const ACCEL: Key<Structured> = Key {
        name: "disturbance.accel",
        default: RequiredFor("constant"),
        range: Any,
        doc: "[gₓ, g_y] for `constant`, each within ±1e6 m/s^2",
    };
    /// `disturbance.frequency`.
    pub const FREQUENCY: Key<f64> = Key {
        name: "disturbance.frequency",
        default: RequiredFor("sine"),
        range: Positive(" of Hz"),
        doc: "Hz for `sine`",
    };
    /// `disturbance.phase`.
    pub const PHASE: Key<f64> = Key {
        name: "disturbance.phase",
        default: Is(0.0),
        range: Finite,
        doc: "rad for `sine`",
    };
    /// `disturbance.std`.
    pub const STD: Key<f64> = Key {
        name: "disturbance.std",
        default: RequiredFor("gust"),
        range: Between(0.0, CAP, " m/s^2"),
        doc: "`gust`: σ of the N(0, σ²) acceleration per axis",
    };
    /// `disturbance.hold`.
    pub const HOLD: Key<f64> = Key {
        name: "disturbance.hold",
        default: RequiredFor("gust"),
        range: Positive(" of seconds"),
        doc: "`gust`: seconds each draw is held",
    };
    /// `disturbance.seed`.
    pub const SEED: Key<u64> = Key {
        name: "disturbance.seed",
        default: Is(0),
        range: Any,
        doc: "`gust`: seed of the draws",
    };
}

/// `[estimator]`.
pub mod estimator {
    use super::super::{Absent::*, Key, Range::*};

    /// `estimator.time_constant`.
    pub const TIME_CONSTANT: Key<f64> = Key {
        name: "estimator.time_constant",
        default: For("disturbance", 0.2),
        range: Between(1e-3, 1e3, " s"),
        doc: "`disturbance`: τ in s, the time constant of the estimate's error, which decays as e^{−t/τ} (0.2 s: a push is learnt to 1 % in 1 s, two of the paper's sampling periods, while one sample at 1 kHz moves the estimate by 0.5 % of its error)",
    };
}

/// `[ocp]`.
pub mod ocp {
    use super::super::{Absent::*, Key, Range::*, Structured};

    /// `ocp.horizon`.
    pub const HORIZON: Key<f64> = Key {
        name: "ocp.horizon",
        default: Required,
        range: Seconds(crate::config::limits::MAX_HORIZON, "horizon"),
        doc: "T in s (a longer one than 100 s is refused as a likely slip of milliseconds)",
    };
    /// `ocp.step`.
    pub const STEP: Key<f64> = Key {
        name: "ocp.step",
        default: Required,
        range: Seconds(crate::config::limits::MAX_GRID_STEP, "grid step"),
        doc: "grid step Δ in s, ≤ T; T and h must be whole multiples of it",
    };
    /// `ocp.q`.
    pub const Q: Key<Structured> = Key {
        name: "ocp.q",
        default: Required,
        range: Any,
        doc: "Q (4×4, on the output point; NY×NY on a named model's outputs): a list (the diagonal) or a list of rows; symmetric positive-definite (a named model's: positive semi-definite)",
    };
    /// `ocp.r`.
    pub const R: Key<Structured> = Key {
        name: "ocp.r",
        default: Required,
        range: Any,
        doc: "R (2×2, on the inputs; NU×NU for a named model): a list (the diagonal) or a list of rows; symmetric positive-definite",
    };
    /// `ocp.terminal.kappa`.
    pub const KAPPA: Key<f64> = Key {
        name: "ocp.terminal.kappa",
        default: RequiredFor("chen_allgower"),
        range: Finite,
        doc: "κ, 0 ≤ κ < −max Re λ(A − BK) (0.866 for the paper)",
    };
    /// `ocp.terminal.p`.
    pub const P: Key<Structured> = Key {
        name: "ocp.terminal.p",
        default: RequiredFor("matrix"),
        range: Any,
        doc: "P of φ = (y − y_ref)ᵀ P (y − y_ref), a named model's (NY×NY, on its outputs): a list (the diagonal) or a list of rows; symmetric positive semi-definite",
    };
}

/// `[control]`.
pub mod control {
    use super::super::{Absent::*, Key, Range::*, Structured};
    use crate::config::{kinds, limits};
    use crate::control::Strategy;

    /// `control.strategy`.
    pub const STRATEGY: Key<&str> = Key {
        name: "control.strategy",
        default: Required,
        range: OneOf(kinds::names::<Strategy>),
        doc: "how computation time is dealt with",
    };
    /// `control.sampling_period`.
    pub const SAMPLING_PERIOD: Key<f64> = Key {
        name: "control.sampling_period",
        default: Required,
        range: Positive(" of seconds"),
        doc: "h in s, ≤ T (so at most 100 s), a whole multiple of Δ",
    };
    /// `control.tick`.
    pub const TICK: Key<f64> = Key {
        name: "control.tick",
        default: Is(0.001),
        range: Between(limits::MIN_TICK, limits::MAX_TICK, " s"),
        doc: "fast-loop period in s; Δ must be a whole multiple of it",
    };
    /// `control.input_min`.
    pub const INPUT_MIN: Key<Structured> = Key {
        name: "control.input_min",
        default: Unset,
        range: Any,
        doc: "lower bounds on the inputs ([u1, u2], [F, τ] for the unicycle model, or one per input of a named model); U must contain 0 (for a named model: its set point's input)",
    };
    /// `control.input_max`.
    pub const INPUT_MAX: Key<Structured> = Key {
        name: "control.input_max",
        default: Unset,
        range: Any,
        doc: "upper bounds on the inputs, given with `control.input_min`",
    };
    /// `control.state_min`.
    pub const STATE_MIN: Key<Structured> = Key {
        name: "control.state_min",
        default: Unset,
        range: Any,
        doc: "lower bounds on the planned states x₁ … x_N, one per state of the model planned on ([x1, x2, x3, x4] for double_integrator, [x, y, theta, v, omega] for unicycle; -inf: free); hard unless control.state_weight softens them",
    };
    /// `control.state_max`.
    pub const STATE_MAX: Key<Structured> = Key {
        name: "control.state_max",
        default: Unset,
        range: Any,
        doc: "upper bounds on the planned states, one per state (inf: free), above control.state_min",
    };
    /// `control.state_weight`.
    pub const STATE_WEIGHT: Key<Structured> = Key {
        name: "control.state_weight",
        default: Unset,
        range: Any,
        doc: "one per state: the L1 weight (cost per unit of violation) that makes its bounds soft, or inf for hard; unset: all hard",
    };
    /// `control.state_margin`.
    pub const STATE_MARGIN: Key<Structured> = Key {
        name: "control.state_margin",
        default: Unset,
        range: Any,
        doc: "one per state: how far inside its bounds the plans keep (a back-off for a robot unlike its model), ≥ 0; unset: 0",
    };
    /// `control.constraint_weight`.
    pub const CONSTRAINT_WEIGHT: Key<Structured> = Key {
        name: "control.constraint_weight",
        default: Unset,
        range: Any,
        doc: "one per path constraint g(x, u) ≤ 0 the model declares (rhcd models lists them): the L1 weight that makes it soft, or inf for hard; unset: all hard",
    };
    /// `control.terminal_constraint_weight`.
    pub const TERMINAL_CONSTRAINT_WEIGHT: Key<Structured> = Key {
        name: "control.terminal_constraint_weight",
        default: Unset,
        range: Any,
        doc: "one per terminal constraint g_N(x) ≤ 0 the model declares: the L1 weight that makes it soft, or inf for hard; unset: all hard",
    };
    /// `control.max_consecutive_misses`.
    pub const MAX_CONSECUTIVE_MISSES: Key<u32> = Key {
        name: "control.max_consecutive_misses",
        default: Is(3),
        range: Any,
        doc: "interval boundaries without a new plan before the fallback law (u = u_ref − K(x − x_ref), or the model's own) takes over (0: only when the held plan's horizon runs out)",
    };
}

/// `[simulation]`.
pub mod simulation {
    use super::super::{Absent::*, Key, Range::*};

    /// `simulation.duration`.
    pub const DURATION: Key<f64> = Key {
        name: "simulation.duration",
        default: Is(20.0),
        range: Positive(" of seconds"),
        doc: "seconds to simulate (at most 1e10 ticks)",
    };
    /// `simulation.plan_delay_ticks`.
    pub const PLAN_DELAY_TICKS: Key<u64> = Key {
        name: "simulation.plan_delay_ticks",
        default: Is(0),
        range: Any,
        doc: "deliver each plan this many ticks after t_{k+1} (exercises the deadline logic)",
    };
}

/// `[reference]`.
pub mod reference {
    use super::super::{Absent::*, Key, Range::*, Structured};

    /// `reference.waypoints`.
    pub const WAYPOINTS: Key<Structured> = Key {
        name: "reference.waypoints",
        default: Unset,
        range: Any,
        doc: "set points [pₓ, p_y] (a named model's: one number per set-point coordinate) (at most 32) visited in turn, cycling; none: the origin",
    };
    /// `reference.dwell`.
    pub const DWELL: Key<f64> = Key {
        name: "reference.dwell",
        default: Unset,
        range: Positive(" of seconds"),
        doc: "seconds at each set point: required with two or more `reference.waypoints`, not needed with one (it is held for good); no upper bound, since a daemon may hold each set point for hours",
    };
    /// `reference.trajectory`.
    pub const TRAJECTORY: Key<&str> = Key {
        name: "reference.trajectory",
        default: Unset,
        range: Any,
        doc: "a CSV file of time-stamped set points, previewed over the horizon: a header `t` and the set point's coordinates by name (`p_x, p_y`, a named model's own), then one row per time (s from the start, increasing), at most 1000 rows; interpolated linearly, the last row held after its time (or `reference.loop`). A relative path is from the config file's directory; not with `reference.waypoints` ([configuration.md](configuration.md#trajectories))",
    };
    /// `reference.loop`.
    pub const LOOP: Key<bool> = Key {
        name: "reference.loop",
        default: Is(false),
        range: Any,
        doc: "start `reference.trajectory` again from its first row after its last, every t_last − t_first seconds (so its last row should repeat its first)",
    };
}
