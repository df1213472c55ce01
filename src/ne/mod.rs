//! Neighbouring-extremal correction (paper Sections III-IV).
//!
//! The backward [`sweep`] along an optimal solution (it lives in [`crate::ocp`],
//! because the LQ and DDP solvers run it too) yields the gains Kᵢ that map a
//! perturbation of the initial state to the first-order change of the optimal
//! input, δuᵢ = −Kᵢ δxᵢ. The [`correction`] module applies them.

pub mod correction;

pub use crate::ocp::{Gains, sweep};
