//! rhcd — receding-horizon control with non-zero computation time.
//!
//! Implements Gholami, Gordon & Rabbath: predict the state one sampling period
//! ahead, solve the optimal control problem from the prediction within the
//! deadline `h`, then correct the precomputed input with neighbouring-extremal
//! (NE) gains once the real state is measured. `docs/design.md` gives the
//! method's discrete formulas, the threads and their rules, the deadline
//! ladder and the data flow of one interval.
//!
//! The control logic is free of threads and clocks: components are plain
//! structs with step functions ([`control`]), built from a [`config`] by
//! [`assemble`] and run by one of two drivers that mirror each other: [`sim`]
//! deterministically in virtual time, [`rt`] on four threads in wall-clock
//! time. Both score a run the same way ([`score`]) and record the same
//! columns ([`trace`]). [`solve`] runs one cold solve (`rhcd solve`). With an
//! external plant the daemon talks to a robot over the [`link`]; [`robot`] is
//! a simulated robot on its other end (`rhcd plant`).
//!
//! # Glossary
//!
//! Each word names one thing throughout the crate:
//!
//! - **tick**: one period of the fast loop ([`control::Grid::tick_period`]);
//!   a tick *number* `n` is a `u64`, at time n · tick period.
//! - **grid step**: Δ, one step of the OCP's grid ([`control::Grid::grid_step`]);
//!   inputs are held over it. Step *i* is an index.
//! - **transition**: F(x, u), the state one grid step on
//!   ([`ocp::Discretization::transition`]).
//! - **interval**: one sampling period h, [t_k, t_{k+1}); one plan per interval
//!   ([`control::Grid::ticks_per_interval`]).
//! - **horizon**: T = N grid steps ([`control::Grid::steps`]).
//! - **plan**: one OCP solution with its NE gains and start tick ([`control::Plan`]).
//! - **sample**: one timestamped measurement of the plant.
//! - **strategy**: `ideal`, `unmodified`, `modified` or `feedback`
//!   ([`control::Strategy`]): how computation time is dealt with.
//! - **correction mode**: what the fast loop adds to u*
//!   ([`ne::correction::Correction`]): none, propagated from δx₀ (Algorithm 1,
//!   strategy `modified`), or feedback at every tick.
//! - **loop configuration**: the fast loop's fixed parameters
//!   ([`control::LoopConfig`], always named `loop_config`).
//! - **planner**: the optimizer as the drivers see it ([`control::Planner`]).
//! - **cold solve**: a solve with no previous plan to warm start from (the
//!   first plan, `rhcd solve`): a multi-start, on a coarser grid when one
//!   divides the horizon ([`ocp::Continuation`]).
//! - **converged**: the KKT residuals of the result within tolerance ([`ocp::Kkt`]).
//! - **link**: the daemon's connection to an external robot ([`link::protocol`]).
#![deny(missing_docs)]

pub mod assemble;
pub mod cli;
pub mod config;
pub mod control;
pub mod csv;
pub mod link;
pub mod model;
pub mod ne;
pub mod ocp;
pub mod plant;
pub mod report;
pub mod rng;
pub mod robot;
pub mod rt;
pub mod score;
pub mod service;
pub mod sim;
pub mod solve;
pub mod trace;
