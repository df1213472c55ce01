//! rhcd — receding-horizon control with non-zero computation time.
//!
//! Implements Gholami, Gordon & Rabbath: predict the state one sampling period
//! ahead, solve the optimal control problem from the prediction within the
//! deadline `h`, then correct the precomputed input with neighbouring-extremal
//! (NE) gains once the real state is measured.
//!
//! The control logic is free of threads and clocks: components are plain
//! structs with step functions ([`control`]), driven either deterministically in
//! virtual time ([`sim`]) or, later, on threads in wall-clock time.
#![deny(missing_docs)]

pub mod build;
pub mod config;
pub mod control;
pub mod model;
pub mod ne;
pub mod ocp;
pub mod plant;
pub mod report;
pub mod rng;
pub mod rt;
pub mod score;
pub mod sim;
pub mod trace;
