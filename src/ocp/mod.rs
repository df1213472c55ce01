//! The optimal control problem (Problem 1, eq. 4) on a grid, its terminal cost,
//! its solvers, and the backward sweep that both the solvers and the NE
//! correction use.
//!
//! The continuous problem is discretized with inputs held on each grid step
//! τᵢ = iΔ: x_{i+1} = F(xᵢ, uᵢ), J = Σ ℓ(xᵢ, uᵢ) + φ(x_N). For a linear model
//! both F and ℓ are exact ([`ZeroOrderHold`]): ℓ is the integral of
//! xᵀQx + uᵀRu over the step, so refining the grid only relaxes the
//! zero-order-hold restriction.

mod box_qp;
pub mod continuation;
mod cost;
mod ddp;
mod discrete;
mod kkt;
mod lq;
mod model_cost;
mod multipliers;
mod output_cost;
mod path_constraints;
mod problem;
mod rk4;
mod solution;
mod solver;
mod stage_reference;
mod state_bounds;
mod sweep;
pub mod terminal;

pub use continuation::Continuation;
pub use cost::{Cost, QuadraticCost, StageCost, TerminalCost};
pub use ddp::{ColdStarts, DdpSettings, DdpSolver, KKT_TOLERANCE, TailPolicy};
pub use discrete::{Discretization, LinearDiscretization, ZeroOrderHold};
pub use kkt::Kkt;
pub use lq::RiccatiSolver;
pub use model_cost::{ModelCost, TerminalWeight};
pub use multipliers::Multipliers;
pub use output_cost::OutputCost;
pub use path_constraints::{
    ConstraintFunctions, Linearized, MAX_CONSTRAINTS, PathConstraints, StagePenalty,
};
pub use problem::{InputBounds, Problem};
pub use rk4::Rk4;
pub use solution::Solution;
pub use solver::{SolveError, SolveReport, Solver};
pub use stage_reference::StageReference;
pub use state_bounds::{Penalty, RHO_MAX, RHO_START, StateBounds};
pub use sweep::{Gains, sweep};
