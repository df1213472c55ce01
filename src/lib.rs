//! rhcd — receding-horizon control with non-zero computation time.
//!
//! Implements Gholami, Gordon & Rabbath: predict the state one sampling period
//! ahead, solve the optimal control problem from the prediction within the
//! deadline `h`, then correct the precomputed input with neighbouring-extremal
//! (NE) gains once the real state is measured. `docs/design.md` gives the
//! method's discrete formulas, the threads and their rules, the deadline
//! ladder (decided in [`control::ladder`]) and the data flow of one interval.
//!
//! The control logic is free of threads and clocks: components are plain
//! structs with step functions ([`control`]), built from a [`config`] by
//! [`assemble`] and run by one of two drivers that mirror each other: [`sim`]
//! deterministically in virtual time, [`rt`] on four threads in wall-clock
//! time. Both score a run the same way ([`score`]) and record the same
//! columns ([`trace`]). [`solve`] runs one cold solve (`rhcd solve`). With an
//! external plant the daemon talks to a robot over the [`link`]; [`robot`] is
//! a simulated robot on its other end (`rhcd plant`). Both keep wall-clock
//! time and place their threads through [`os`].
//!
//! # Glossary
//!
//! Each word (tick, grid step, interval, plan, ladder, cold solve, …) names
//! one thing throughout the crate; the one glossary is in `docs/design.md`,
//! section "Glossary", with where each lives in the code.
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
pub mod os;
pub mod plant;
pub mod report;
pub mod rng;
pub mod robot;
pub mod ros2;
pub mod rt;
pub mod score;
pub mod service;
pub mod sim;
pub mod solve;
pub mod trace;

/// The linear algebra a model is written in ([`model::ModelSpec`] takes and
/// returns its `SVector`s): a model's crate uses `rhcd::nalgebra`, so that
/// its vectors are the very types rhcd's are, with no nalgebra version of
/// its own to keep in step.
pub use nalgebra;
