//! Shared helpers: the repository's configs and trace comparisons.

use rhcd::config::{Config, raw::Overrides};
use rhcd::control::Strategy;
use rhcd::sim::{self, SimOptions, SimReport, Trace};
use std::path::PathBuf;

/// A file of the repository.
pub fn repo_file(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// config/paper.toml, validated.
pub fn paper() -> Config {
    load("config/paper.toml")
}

/// A repository config, validated.
pub fn load(rel: &str) -> Config {
    Config::load(&repo_file(rel), &Overrides::default()).expect("repository config is valid")
}

/// config/paper.toml with `extra` TOML appended, validated.
pub fn paper_plus(extra: &str) -> Config {
    let text = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap();
    Config::parse(
        &format!("{text}\n{extra}\n"),
        "paper+",
        &Overrides::default(),
    )
    .unwrap()
}

/// The built `rhcd` binary, ready for arguments.
pub fn rhcd_command() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_rhcd"))
}

/// `rhcd ARGS…` started, its stderr on a pipe (to be read at its end), its
/// stdout discarded.
pub fn spawn_rhcd(args: &[&str]) -> std::process::Child {
    rhcd_command()
        .args(args)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap()
}

/// Runs the built binary with `args` to its end.
pub fn rhcd(args: &[&str]) -> std::process::Output {
    rhcd_command().args(args).output().unwrap()
}

/// config/paper.toml with `from` replaced by `to` in its text.
pub fn paper_edited(from: &str, to: &str) -> Config {
    let text = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap();
    assert!(text.contains(from), "paper.toml has no {from:?}");
    Config::parse(&text.replace(from, to), "edited", &Overrides::default()).unwrap()
}

/// The largest |a − b| over the columns both traces share, ignoring `t`.
pub fn max_state_difference(a: &Trace, b: &Trace, columns: &[&str]) -> f64 {
    assert_eq!(a.len(), b.len());
    columns
        .iter()
        .map(|c| {
            let (x, y) = (a.column(c).unwrap(), b.column(c).unwrap());
            x.iter()
                .zip(&y)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

/// The output-coordinate states.
pub const STATES: [&str; 4] = ["x1", "x2", "x3", "x4"];

/// `cfg` simulated under `strategy`.
pub fn simulate(cfg: &Config, strategy: Strategy) -> SimReport {
    sim::run(&cfg.with_strategy(strategy), &SimOptions::default()).unwrap()
}

/// The zero-computation-time controller holding u = 0 on the first interval,
/// as Algorithm 1 does: the reference `modified` must match.
pub fn ideal_zero_first(cfg: &Config) -> SimReport {
    let opts = SimOptions {
        zero_first_interval: true,
        ..SimOptions::default()
    };
    sim::run(&cfg.with_strategy(Strategy::Ideal), &opts).unwrap()
}
