//! Reports of finished runs and solves: the paper's figures ([`write_figures`]),
//! `figures`' cost table ([`cost_table`]), `simulate`'s summary
//! ([`simulation_summary`]) and `solve`'s ([`SolveSummary`]).

mod figures;
mod solve;
mod text;

pub use figures::{FigureError, figure_paths, write_figures};
pub use solve::SolveSummary;
pub use text::{TAIL_SECONDS, cost_table, simulation_summary};
