//! Reports of finished simulations: the paper's figures ([`write_figures`]),
//! `figures`' cost table ([`cost_table`]) and `simulate`'s summary
//! ([`simulation_summary`]).

mod figures;
mod text;

pub use figures::{FigureError, figure_paths, write_figures};
pub use text::{TAIL_SECONDS, cost_table, simulation_summary};
