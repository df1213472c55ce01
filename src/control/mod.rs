//! The two control components and what passes between them.
//!
//! The [`Optimizer`] (behind the [`Planner`] trait) runs once per sampling period h: it predicts x(t_{k+1}),
//! solves the OCP from the prediction and sweeps for the NE gains, producing a
//! [`Plan`]. The [`FastLoop`] runs every tick: it adopts the newest plan at its
//! start time, corrects the precomputed input and falls back to the terminal
//! law when no usable plan is held, by the rules of the [`ladder`]. Neither owns a thread or a clock: a driver
//! gives them ticks.

pub mod angles;
mod estimator;
mod fast_loop;
mod grid;
pub mod ladder;
mod law;
mod optimizer;
mod plan;
mod planner;
mod predict;
mod reference;
mod safety;
mod strategy;
mod trajectory;
pub mod tryout;

pub use angles::Angles;
pub use estimator::{Estimator, EstimatorStats, ObserverDesign, holding_input};
pub use fast_loop::{FastLoop, LoopStats};
pub use grid::Grid;
pub use law::{FallbackLaw, LoopConfig, LoopState, Mode, VectorField};
pub use optimizer::Optimizer;
pub use plan::Plan;
pub use planner::{Evaluation, OptimizerError, OutputMap, Planner, Request};
pub use reference::{Lift, MAX_WAYPOINTS, Reference, TooManyWaypoints};
pub use safety::{ANGLE_UNIT, Envelope, SETPOINT_MARGIN, SafetyConfig, TripCause};
pub use strategy::{Strategy, UnknownStrategy};
pub use trajectory::{MAX_TRAJECTORY_ROWS, Trajectory, TrajectoryError};
