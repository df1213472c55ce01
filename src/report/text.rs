//! The text the commands print: `simulate`'s summary and `figures`' cost table.

use crate::config::Config;
use crate::control::Strategy;
use crate::sim::SimReport;
use crate::sim::tracking::{REGULATED, SET_POINT, TrackingReport};
use std::fmt::Write;

/// Seconds at the end of a run over which the table measures the amplitude
/// left (the paper's oscillation criterion).
pub const TAIL_SECONDS: f64 = 5.0;

/// What `simulate` prints: strategy, duration, closed-loop cost (and, with
/// input bounds, the cost of the same run without them), final state,
/// whether the robot got there (the regulated point's error at the end of
/// each dwell, and which CSV columns hold it), deadline counters, the largest
/// prediction error and Proposition 1's (b·h)².
pub fn simulation_summary(cfg: &Config, run: &SimReport, unbounded: Option<&SimReport>) -> String {
    let s = &run.stats;
    let mut out = String::new();
    let final_state: Vec<String> = run
        .final_state
        .iter()
        .map(|(n, v)| format!("{n}={v:.6}"))
        .collect();
    let bh = run.max_disturbance * cfg.grid.sampling_period;
    // Writing to a String cannot fail.
    let _ = writeln!(out, "strategy: {}", cfg.control.strategy);
    let _ = writeln!(
        out,
        "duration: {} s ({} ticks)",
        cfg.simulation.duration, s.cycles
    );
    let _ = writeln!(out, "closed-loop cost: {:.6}", run.cost);
    if let Some(free) = unbounded {
        let _ = writeln!(
            out,
            "closed-loop cost without input bounds: {:.6}",
            free.cost
        );
    }
    let _ = writeln!(out, "final state: {}", final_state.join(" "));
    if cfg.constraints.state.is_some() {
        // Which state, and when: a start beyond a bound crosses it at t = 0,
        // before any plan.
        let at = match s.max_state_crossing_at {
            Some((j, tick)) => {
                let name = run.final_state.get(j).map_or("a state", |(n, _)| n);
                let t = tick as f64 * cfg.grid.tick_period;
                let start = if tick == 0 { ", the start" } else { "" };
                format!("{name} at t = {t:.3} s{start}")
            }
            None => "none".to_string(),
        };
        let _ = writeln!(
            out,
            "state bounds: largest crossing {:.6} ({at}; at a tick, in the state's units)",
            s.max_state_crossing
        );
    }
    if !cfg.constraints.path_weight.is_empty() {
        let _ = writeln!(
            out,
            "constraints: largest crossing {:.6} (g > 0 at a tick and its input, in the constraint's unit)",
            s.max_constraint_crossing
        );
    }
    tracking(&mut out, &run.tracking);
    let _ = writeln!(
        out,
        "deadline misses: {}  late adoptions: {}  fallbacks: {}  solver failures: {}",
        s.deadline_misses,
        s.late_adoptions,
        s.fallbacks,
        run.solver_failures()
    );
    let _ = writeln!(
        out,
        "max |dx0|: {:.6}  (b*h)^2: {:.6}",
        s.pred_error_max,
        bh * bh
    );
    let e = &s.estimator;
    if e.innovations > 0 {
        let _ = writeln!(
            out,
            "disturbance estimate: d = [{:.6}, {:.6}] (on the disturbed states' derivatives)  innovation RMS: {:.3e} over {} samples",
            e.disturbance[0], e.disturbance[1], e.innovation_rms, e.innovations
        );
    }
    let _ = writeln!(
        out,
        "safety trips: {}  last cause: {}  safe ticks: {}",
        s.safety_trips,
        s.last_trip.map_or("none", |c| c.name()),
        s.safe_ticks
    );
    out
}

/// The tracking lines: which columns are the regulated point, then one line
/// per dwell end kept, `set point (2, 2): final error 0.012 m` for the last.
fn tracking(out: &mut String, t: &TrackingReport) {
    if t.error.ticks > 0 {
        let _ = writeln!(
            out,
            "tracking error (regulated point vs r(t) at each tick): rms {:.6} m  max {:.6} m",
            t.error.rms, t.error.max
        );
    }
    if t.ends.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "regulated point: CSV columns {}, {} (set point: {}, {})",
        REGULATED[0], REGULATED[1], SET_POINT[0], SET_POINT[1]
    );
    if t.earlier > 0 {
        let _ = writeln!(
            out,
            "{} earlier dwells: largest error at their end {:.6} m",
            t.earlier, t.earlier_max_error
        );
    }
    for end in &t.ends {
        let [x, y] = end.set_point;
        if end.last {
            let _ = writeln!(out, "set point ({x}, {y}): final error {:.6} m", end.error);
        } else {
            let _ = writeln!(
                out,
                "set point ({x}, {y}) until t = {:.3} s: error {:.6} m",
                end.t, end.error
            );
        }
    }
}

/// The markdown table `figures` prints: closed-loop cost and the amplitude of
/// `tails` over the last `seconds` (the paper's: x2 and x4 over the last
/// [`TAIL_SECONDS`]), one row per strategy.
pub fn cost_table(runs: &[(Strategy, SimReport)], tails: &[&str], seconds: f64) -> String {
    let titles: Vec<String> = tails
        .iter()
        .map(|c| format!("max |{c}|, last {seconds} s"))
        .collect();
    let widths: Vec<usize> = titles.iter().map(|t| t.chars().count().max(18)).collect();
    let mut out = String::from("| strategy   | closed-loop cost |");
    let mut rule = String::from("|------------|------------------|");
    for (t, w) in titles.iter().zip(&widths) {
        let _ = write!(out, " {t:<w$} |");
        let _ = write!(rule, "{}|", "-".repeat(w + 2));
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "{rule}");
    for (strategy, run) in runs {
        let _ = write!(out, "| {:<10} | {:>16.4} |", strategy.name(), run.cost);
        for (c, w) in tails.iter().zip(&widths) {
            let tail = crate::score::tail_max(&run.trace, c, seconds).unwrap_or(f64::NAN);
            let _ = write!(out, " {tail:>w$.4} |");
        }
        let _ = writeln!(out);
    }
    out
}
