//! Configuration: TOML parsed into raw structs ([`raw`]), then validated into
//! typed values ([`Config`]). Every problem is a [`ConfigError`] whose one-line
//! message names the key and the value at fault; nothing runs before the whole
//! file has been validated.

mod by_name;
pub mod catalogue;
mod constraints;
pub mod defaults;
mod estimator;
mod file;
pub mod keys;
mod kinds;
pub mod limits;
mod overrides;
mod parse;
pub mod raw;
mod raw_daemon;
mod raw_ros2;
mod reloadable;
pub mod ros2;
mod seat;
pub mod shipped;
mod suggest;
mod time_hint;
mod trajectory;
mod validate;

pub use constraints::{Constraints, InputBoundsSpec, StateBoundsSpec};
pub use estimator::{EstimatorSpec, RawEstimator};
pub use file::LoadedFile;
pub use reloadable::{Reloadable, ReloadableKey};
pub use seat::Role;
pub use validate::echo;

use crate::control::{Grid, SafetyConfig, Strategy};
use crate::model::UnicycleParams;
use crate::plant::Disturbance;
use nalgebra::{SMatrix, Vector4};
use std::path::Path;

/// Why a configuration was refused.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The file is not valid TOML, or a key is unknown, missing or of the
    /// wrong type.
    #[error("{location}: {message}")]
    Parse {
        /// `file:line:column`, and the key path where known.
        location: String,
        /// What is wrong.
        message: String,
    },
    /// A value is out of range or inconsistent with another.
    #[error("{key} = {value}: {reason}")]
    Invalid {
        /// The dotted key, e.g. `ocp.horizon`.
        key: String,
        /// The offending value as written.
        value: String,
        /// Why it is refused.
        reason: String,
    },
}

/// What the controller plans on.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelKind {
    /// The output point as a double integrator (eq. 20), through the plant's
    /// feedback linearization: the paper's controller, solved exactly.
    DoubleIntegrator,
    /// The unicycle itself (x, y, θ, v, ω; inputs F, τ), solved by DDP: no
    /// feedback linearization, and input bounds apply to F and τ.
    Unicycle,
    /// A model known by name ([`crate::model::registry`]: the cart-pole, the
    /// kinematic unicycle, or one a user's program registered), planned on
    /// directly with automatic derivatives. Its plant is the same model.
    Named(Box<NamedSpec>),
}

/// Everything the config says about a named model, validated against its
/// description: the sizes are the model's (NX states, NU inputs, NY
/// outputs). The paper-model fields of [`Config`] (`ocp`,
/// `plant.initial_state`) are not used for it; its constraints are in
/// [`Config::constraints`], as every model's are.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedSpec {
    /// The model's description.
    pub info: &'static dyn crate::model::ModelInfo,
    /// `[model]`'s parameter values, in the description's order.
    pub model: Vec<f64>,
    /// The plant's (`[plant]`, or `[plant.robot]` for an external one),
    /// each defaulting to the model's.
    pub plant: Vec<f64>,
    /// `plant.initial_state`: NX numbers, in the model's state.
    pub initial_state: Vec<f64>,
    /// `ocp.q`: NY × NY, on the output.
    pub q: nalgebra::DMatrix<f64>,
    /// `ocp.r`: NU × NU.
    pub r: nalgebra::DMatrix<f64>,
    /// `[ocp.terminal]`.
    pub terminal: NamedTerminal,
}

/// The terminal cost of a named model.
#[derive(Clone, Debug, PartialEq)]
pub enum NamedTerminal {
    /// Chen and Allgöwer's P (the paper's reference \[3\]) from the
    /// linearization at the set point's equilibrium, with state weight
    /// CᵀQC (C = ∂y/∂x there): `kind = "chen_allgower"`.
    ChenAllgower {
        /// κ ≥ 0.
        kappa: f64,
    },
    /// The CARE solution of that linearization: `kind = "lqr"` (or `"care"`).
    Lqr,
    /// φ = (y − y_ref)ᵀ P (y − y_ref): `kind = "matrix"`, P (NY × NY,
    /// symmetric positive semi-definite) given as `p`.
    Matrix(nalgebra::DMatrix<f64>),
}

/// Which plant is simulated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlantKind {
    /// Eq. 22: the double integrator plus the disturbance.
    DoubleIntegrator,
    /// The full unicycle through the feedback linearization.
    Unicycle {
        /// M, J, L_a.
        params: UnicycleParams,
        /// The initial heading θ(0) in radians.
        theta0: f64,
    },
    /// The named model of [`ModelKind::Named`], with the plant's parameters
    /// and initial state given there.
    Named,
}

/// The simulated plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantSpec {
    /// Its kind.
    pub kind: PlantKind,
    /// x(0) in output coordinates (pₓ, ṗₓ, p_y, ṗ_y).
    pub initial_state: Vector4<f64>,
    /// RK4 steps per fast-loop tick.
    pub substeps: u32,
    /// The plant is a robot in another process, on the other end of
    /// [`Config::link`] (`plant.kind = "external"`) or a ROS 2 participant
    /// ([`Config::ros2`], `plant.kind = "ros2"`); the fields above are then
    /// `[plant.robot]`'s: what `rhcd plant` and `simulate` simulate.
    pub external: bool,
    /// States a second, as declared (`plant.state_rate`, or
    /// `ros2.state_rate`): a simulated plant delivers a sample every
    /// 1/rate s, `rhcd plant` sends at it. None: one a tick.
    pub state_rate: Option<f64>,
}

/// The UDP link to an external plant (`docs/protocol.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct LinkSpec {
    /// The daemon's address.
    pub listen: std::net::SocketAddr,
    /// Sources whose datagrams are accepted; others are dropped and counted.
    pub allow: Vec<std::net::IpAddr>,
    /// The robot zeroes its inputs when none has arrived for this long, ns
    /// (sent with every input).
    pub timeout_ns: u64,
    /// The shared key's file (`link.key_file`): datagrams are signed.
    pub key_file: Option<std::path::PathBuf>,
}

/// How the terminal weight P is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TerminalKind {
    /// Chen & Allgöwer's Lyapunov equation with margin κ.
    ChenAllgower {
        /// κ.
        kappa: f64,
    },
    /// The CARE solution (κ = 0).
    Care,
}

/// The optimal control problem's weights (its grid is [`Config::grid`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OcpSpec {
    /// Q.
    pub q: SMatrix<f64, 4, 4>,
    /// R.
    pub r: SMatrix<f64, 2, 2>,
    /// How P is chosen (P itself is computed by the builder, `assemble::design`).
    pub terminal: TerminalKind,
}

/// The controller's strategy and deadline ladder (its timing is [`Config::grid`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlSpec {
    /// The strategy.
    pub strategy: Strategy,
    /// Consecutive deadline misses before the terminal law takes over (0: none).
    pub max_consecutive_misses: u32,
}

/// The virtual-time run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationSpec {
    /// Seconds to simulate.
    pub duration: f64,
    /// duration / tick period, rounded.
    pub duration_ticks: u64,
    /// Extra ticks of plan delay (deadline tests).
    pub plan_delay_ticks: u64,
}

/// Thread placement and OS real-time features of the daemon; each degrades
/// to one warning when the OS refuses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RealtimeSpec {
    /// Pin threads to cores at all.
    pub pin: bool,
    /// Core of the fast-loop thread.
    pub fast_core: usize,
    /// Core of the plant thread.
    pub plant_core: usize,
    /// Core of the optimizer and reporter threads.
    pub optimizer_core: usize,
    /// SCHED_FIFO priority of the fast loop (0: normal scheduling).
    pub fast_priority: i32,
    /// SCHED_FIFO priority of the plant (0: normal scheduling).
    pub plant_priority: i32,
    /// SCHED_FIFO priority of the optimizer (0: normal scheduling).
    pub optimizer_priority: i32,
    /// Lock all memory (mlockall) against page faults.
    pub mlockall: bool,
    /// Busy-wait this long before each deadline instead of sleeping through it.
    pub spin_ns: u64,
    /// Timer slack of the timed threads (PR_SET_TIMERSLACK), ns.
    pub timer_slack_ns: u64,
}

/// Faults injected by the daemon for tests and soak, active for t ∈ [start, stop).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultSpec {
    /// Fixed extra solver time, seconds.
    pub solver_delay: f64,
    /// Uniform random extra solver time in [0, jitter], seconds.
    pub solver_jitter: f64,
    /// Every this many intervals, a spike (0: none).
    pub spike_every: u64,
    /// Extra solver time of a spike, seconds.
    pub spike: f64,
    /// Probability that a solve fails.
    pub failure_rate: f64,
    /// Probability that a plan is published with a NaN in it.
    pub nan_rate: f64,
    /// Probability that a plant sample is not delivered.
    pub sensor_dropout_rate: f64,
    /// Once, at the first tick at or after `start`, the fast thread stalls
    /// this long, seconds (0: never): what a liveness check must notice.
    pub fast_stall: f64,
    /// Faults start at this time, seconds.
    pub start: f64,
    /// Faults stop at this time, seconds.
    pub stop: f64,
    /// Seed of the fault draws.
    pub seed: u64,
}

impl FaultSpec {
    /// True when faults are active at time `t`.
    pub fn active(&self, t: f64) -> bool {
        (self.start..self.stop).contains(&t)
    }
}

/// A validated configuration. `reference`, `summary_interval`, `log_level`,
/// `faults` and `safety` are what a reload may change: [`Reloadable`] is
/// their declaration, and [`Config::reloadable`] lists them.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// The controller's model.
    pub model: ModelKind,
    /// The bounds on the plans' inputs and states, for every model.
    pub constraints: Constraints,
    /// The plant.
    pub plant: PlantSpec,
    /// The disturbance g.
    pub disturbance: Disturbance,
    /// What the fast loop estimates beyond its samples.
    pub estimator: EstimatorSpec,
    /// The time grid: tick period, grid step, sampling period, horizon.
    pub grid: Grid,
    /// The OCP's weights.
    pub ocp: OcpSpec,
    /// The controller.
    pub control: ControlSpec,
    /// The simulation.
    pub simulation: SimulationSpec,
    /// The set points.
    pub reference: crate::control::Reference,
    /// The daemon's threads.
    pub realtime: RealtimeSpec,
    /// Injected faults.
    pub faults: FaultSpec,
    /// Seconds between periodic summaries of the daemon.
    pub summary_interval: f64,
    /// The fast loop's safe state, in ticks.
    pub safety: SafetyConfig,
    /// The link to an external plant.
    pub link: LinkSpec,
    /// `[ros2]`: the robot is a ROS 2 participant (`plant.kind = "ros2"`;
    /// then `plant.external` is set too).
    pub ros2: Option<ros2::Ros2Spec>,
    /// The log filter (`report.log_level`).
    pub log_level: String,
    /// The control socket's path, if any (`service.control_socket`).
    pub control_socket: Option<std::path::PathBuf>,
}

impl Config {
    /// The names of the set point's coordinates: (p_x, p_y) for the paper's
    /// models, the named model's own otherwise (the cart-pole's p alone).
    pub fn setpoint_names(&self) -> Vec<&'static str> {
        match &self.model {
            ModelKind::Named(spec) => spec.info.setpoint().iter().map(|v| v.name).collect(),
            _ => vec!["p_x", "p_y"],
        }
    }

    /// The same configuration with another strategy (for comparing them).
    pub fn with_strategy(&self, strategy: Strategy) -> Self {
        let mut cfg = self.clone();
        cfg.control.strategy = strategy;
        cfg
    }

    /// Reads, parses and validates the file at `path`.
    pub fn load(path: &Path, overrides: &raw::Overrides) -> Result<Self, ConfigError> {
        Self::load_file(path, overrides).map(|(cfg, _)| cfg)
    }

    /// [`Config::load`], with the file as loaded, from which a reload tells
    /// which keys changed.
    pub fn load_file(
        path: &Path,
        overrides: &raw::Overrides,
    ) -> Result<(Self, LoadedFile), ConfigError> {
        let text = file::read_capped(path)?;
        let mut raw = parse::parse(&text, &path.display().to_string())?;
        overrides.apply(&mut raw)?;
        let mut cfg = validate::validate(&raw)?;
        // A relative key file or trajectory is the config's neighbour,
        // wherever the daemon was started from.
        let dir = path.parent().unwrap_or(Path::new(""));
        if let Some(key) = cfg.link.key_file.as_mut()
            && key.is_relative()
        {
            *key = dir.join(&*key);
        }
        trajectory::attach(&mut cfg, &raw.reference, trajectory::Files::Dir(dir))?;
        Ok((cfg, LoadedFile::new(path, &raw)))
    }

    /// Parses and validates TOML `text`; `origin` names it in messages.
    pub fn parse(
        text: &str,
        origin: &str,
        overrides: &raw::Overrides,
    ) -> Result<Self, ConfigError> {
        Self::parse_beside(text, origin, overrides, &[])
    }

    /// [`Config::parse`], a trajectory named `files[i].0` read from the
    /// text `files[i].1` (a shipped config's companions); any other
    /// relative trajectory is from the working directory.
    pub fn parse_beside(
        text: &str,
        origin: &str,
        overrides: &raw::Overrides,
        files: &[(&'static str, &'static str)],
    ) -> Result<Self, ConfigError> {
        let mut raw = parse::parse(text, origin)?;
        overrides.apply(&mut raw)?;
        let mut cfg = validate::validate(&raw)?;
        trajectory::attach(&mut cfg, &raw.reference, trajectory::Files::Shipped(files))?;
        Ok(cfg)
    }
}

#[cfg(test)]
mod tests;
