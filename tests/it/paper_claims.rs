//! The paper's claims on its Section VI example (config/paper.toml).

use crate::common::*;
use rhcd::control::Strategy;
use rhcd::plant::Disturbance;
use rhcd::setup::run_simulation;

#[test]
fn modified_equals_zero_delay_rhc_with_zero_first_interval() {
    // Paper, Section IV: with a linear model the NE correction recovers the
    // exact solution from the actual state, so Algorithm 1 is the
    // zero-computation-time controller (which, like it, holds u = 0 first).
    let cfg = paper();
    let modified = run_simulation(&cfg, Strategy::Modified, false).unwrap();
    let ideal = run_simulation(&cfg, Strategy::Ideal, true).unwrap();
    let diff = max_state_difference(&modified.trace, &ideal.trace, &STATES);
    assert!(diff <= 1e-6, "max state difference {diff:e}");
    // And the prediction errors it corrected were real, not zero.
    assert!(
        modified.stats.pred_error_max > 0.1,
        "{}",
        modified.stats.pred_error_max
    );
    assert_eq!(modified.stats.deadline_misses, 0);
}

#[test]
fn without_disturbance_all_delayed_strategies_coincide() {
    let mut cfg = paper();
    cfg.disturbance = Disturbance::None;
    let ideal = run_simulation(&cfg, Strategy::Ideal, true).unwrap();
    for s in [Strategy::Unmodified, Strategy::Modified, Strategy::Feedback] {
        let run = run_simulation(&cfg, s, false).unwrap();
        let diff = max_state_difference(&run.trace, &ideal.trace, &STATES);
        assert!(diff <= 1e-9, "{s}: max state difference {diff:e}");
        assert!(
            run.stats.pred_error_max <= 1e-9,
            "{s}: {}",
            run.stats.pred_error_max
        );
    }
}

#[test]
fn unmodified_keeps_oscillating_where_modified_settles() {
    let cfg = paper();
    let unmodified = run_simulation(&cfg, Strategy::Unmodified, false).unwrap();
    let modified = run_simulation(&cfg, Strategy::Modified, false).unwrap();
    for c in ["x2", "x4"] {
        let (u, m) = (
            tail_max(&unmodified.trace, c, 5.0),
            tail_max(&modified.trace, c, 5.0),
        );
        assert!(u >= 10.0 * m, "{c}: unmodified {u}, modified {m}");
    }
    assert!(modified.cost < unmodified.cost);
}

#[test]
fn halving_the_grid_step_changes_the_modified_cost_by_under_half_a_percent() {
    let coarse = run_simulation(&paper(), Strategy::Modified, false).unwrap();
    let fine_cfg = paper_edited("step = 0.05", "step = 0.025");
    assert_eq!(fine_cfg.ocp.steps, 200);
    let fine = run_simulation(&fine_cfg, Strategy::Modified, false).unwrap();
    let rel = (coarse.cost - fine.cost).abs() / fine.cost;
    assert!(
        rel < 0.005,
        "costs {} and {}: {:.3} %",
        coarse.cost,
        fine.cost,
        100.0 * rel
    );
}

#[test]
fn proposition_1_figure_matches_the_papers_value() {
    // |g| ≤ 0.5·√2 for the paper's disturbance, so (b·h)² ≤ 0.125: the paper's figure.
    let cfg = paper();
    let run = run_simulation(&cfg, Strategy::Modified, false).unwrap();
    let bh2 = (run.max_disturbance * cfg.control.sampling_period).powi(2);
    assert!(bh2 <= 0.125 + 1e-12 && bh2 > 0.12, "(b h)^2 = {bh2}");
}
