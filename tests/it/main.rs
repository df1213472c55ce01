//! Integration tests, one binary (each extra test binary costs a link).

mod cli;
mod common;
mod deadlines;
mod ne_gains;
mod ocp_oracles;
mod paper_claims;
mod plants;
