//! Integration tests, one binary (each extra test binary costs a link).

mod alloc_counter;
mod angles;
mod cartpole;
mod cli;
mod common;
mod constraints;
mod ctl;
mod daemon;
mod deadlines;
mod embedded;
mod envelope;
mod guard_reload;
mod guard_socket;
mod hostile;
mod hot_paths;
mod licence;
mod lifecycle;
mod link;
mod link_flood;
mod long_run;
mod named_models;
mod ne_gains;
mod new_model;
mod nonlinear;
mod notify;
mod ocp_oracles;
mod outputs;
mod paper_claims;
mod parameter_ranges;
mod peer;
mod peer_nmpc;
mod plants;
mod plot;
mod plot_hostile;
mod plot_labels;
mod quiet_refusal;
mod readme;
mod reload;
mod ros2;
mod run_assert;
mod safety;
mod said_once;
mod sample_rate;
mod second_signal;
mod service;
mod state_bounds;
mod state_bounds_paper;
mod trial;
mod tryout;
mod unit_file;

mod user_model;
mod verdict;
mod warm_start;

#[global_allocator]
static ALLOCATOR: alloc_counter::Counting = alloc_counter::Counting;
