//! The commands that run in virtual time and print a report: `simulate`,
//! `solve` and `figures`. Each opens its outputs before the work, so that a
//! bad path fails at once, and refuses a config the builder refuses (κ out of
//! range) before any output exists.

use super::print;
use crate::assemble::Models;
use crate::config::Config;
use crate::control::Strategy;
use crate::csv::{CsvFile, Open};
use crate::report::{
    SolveSummary, TAIL_SECONDS, cost_table, figure_paths, figure_states, simulation_summary,
    write_figures,
};
use crate::sim::{self, SimOptions};
use anyhow::Context;
use std::path::Path;

/// How `solve` prints its result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum SolveFormat {
    /// One `key value` line each.
    Text,
    /// One JSON object.
    Json,
}

/// Creates the CSV file at `path`, if one is asked for. The offline
/// commands wait for a FIFO's reader: their rows are worth waiting for.
fn create_csv(path: Option<&Path>) -> anyhow::Result<Option<CsvFile>> {
    path.map(|path| {
        CsvFile::create(path, Open::Wait)
            .with_context(|| format!("cannot create {}", path.display()))
    })
    .transpose()
}

/// Flushes `csv`, naming `path` in its error.
fn finish_csv(csv: CsvFile, path: &Path) -> anyhow::Result<()> {
    csv.finish()
        .with_context(|| format!("cannot write {}", path.display()))
}

/// `rhcd simulate`: one strategy's run, its trace streamed to `out`.
pub(super) fn simulate(
    models: &impl Models,
    cfg: &Config,
    out: Option<&Path>,
) -> anyhow::Result<()> {
    crate::assemble::check(cfg)?;
    let opts = SimOptions::default();
    // The rows stream to the CSV as they are made: constant memory for any
    // duration.
    let run = match (out, create_csv(out)?) {
        (Some(path), Some(mut csv)) => {
            let run = sim::run_into_with(models, cfg, &opts, &mut csv)?;
            finish_csv(csv, path)?;
            run
        }
        _ => sim::run_into_with(models, cfg, &opts, &mut ())?,
    };
    let unbounded = sim::run_without_bounds(cfg, &opts)?;
    print(&simulation_summary(cfg, &run, unbounded.as_ref()))?;
    if let Some(cause) = run.fatal_trip() {
        let t = run.stats.cycles.saturating_sub(1) as f64 * cfg.grid.tick_period;
        anyhow::bail!("safety trip at t = {t} s: {cause}: {}", cause.explanation());
    }
    if run.every_solve_failed() {
        let failed = format!(
            "every solve failed ({} of them, no plan adopted)",
            run.solver_failures()
        );
        return Err(match run.last_failure {
            Some(last) => anyhow::Error::new(last).context(format!("{failed}; the last")),
            None => anyhow::anyhow!(failed),
        });
    }
    Ok(())
}

/// `rhcd solve`: one cold solve, its plan written to `out`.
pub(super) fn solve(
    models: &impl Models,
    cfg: &Config,
    out: Option<&Path>,
    format: SolveFormat,
) -> anyhow::Result<()> {
    crate::assemble::check(cfg)?;
    let csv = create_csv(out)?;
    let s = crate::solve::run_with(models, cfg).inspect_err(|_| {
        // No plan: no empty file left behind either.
        if let Some(path) = out.filter(|_| csv.is_some()) {
            let _ = std::fs::remove_file(path);
        }
    })?;
    if let (Some(path), Some(mut csv)) = (out, csv) {
        s.write_plan(&mut csv);
        finish_csv(csv, path)?;
    }
    let summary = SolveSummary::of(&s);
    print(&match format {
        SolveFormat::Json => summary.json(),
        SolveFormat::Text => summary.text(),
    })
}

/// `rhcd figures`: the four strategies' runs, the paper's figures and the
/// cost table.
pub(super) fn figures(models: &impl Models, cfg: &Config, dir: &Path) -> anyhow::Result<()> {
    crate::assemble::check(cfg)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let states = figure_states(cfg);
    for path in figure_paths(dir, &states) {
        std::fs::File::create(&path)
            .with_context(|| format!("cannot create {}", path.display()))?;
    }
    let mut runs = Vec::new();
    for strategy in Strategy::ALL {
        // The config's reference is tried once, by the run of its own
        // strategy; the others compare with it.
        let opts = SimOptions {
            reference_tried: strategy != cfg.control.strategy,
            ..SimOptions::default()
        };
        let run = sim::run_with(models, &cfg.with_strategy(strategy), &opts)?;
        runs.push((strategy, run));
    }
    let plotted: Vec<_> = runs
        .iter()
        .filter(|(s, _)| *s != Strategy::Feedback)
        .map(|(s, r)| (*s, &r.trace))
        .collect();
    let mut text = String::new();
    for path in write_figures(dir, &states, &plotted)? {
        text += &format!("wrote {}\n", path.display());
    }
    // The paper's table: the output point's velocities over the last 5 s; a
    // named model's: every state over the last quarter of the run, at most 5 s.
    let (tails, seconds) = match cfg.model {
        crate::config::ModelKind::Named(_) => {
            (states, TAIL_SECONDS.min(cfg.simulation.duration / 4.0))
        }
        _ => (vec!["x2", "x4"], TAIL_SECONDS),
    };
    print(&format!("{text}\n{}", cost_table(&runs, &tails, seconds)))
}
