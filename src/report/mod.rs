//! Reports of finished runs: the paper's figures and the cost table.

mod figures;

pub use figures::{FigureError, write_figures};
