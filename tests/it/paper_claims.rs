//! The paper's claims on its Section VI example (config/paper.toml).

use crate::common::*;
use rhcd::control::Strategy;
use rhcd::plant::Disturbance;

#[test]
fn modified_equals_zero_delay_rhc_with_zero_first_interval() {
    // Paper, Section IV: with a linear model the NE correction recovers the
    // exact solution from the actual state, so Algorithm 1 is the
    // zero-computation-time controller (which, like it, holds u = 0 first).
    let cfg = paper();
    let modified = simulate(&cfg, Strategy::Modified);
    let ideal = ideal_zero_first(&cfg);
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
    let ideal = ideal_zero_first(&cfg);
    for s in [Strategy::Unmodified, Strategy::Modified, Strategy::Feedback] {
        let run = simulate(&cfg, s);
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
    let unmodified = simulate(&cfg, Strategy::Unmodified);
    let modified = simulate(&cfg, Strategy::Modified);
    for c in ["x2", "x4"] {
        let (u, m) = (
            rhcd::score::tail_max(&unmodified.trace, c, 5.0).unwrap(),
            rhcd::score::tail_max(&modified.trace, c, 5.0).unwrap(),
        );
        assert!(u >= 10.0 * m, "{c}: unmodified {u}, modified {m}");
    }
    assert!(modified.cost < unmodified.cost);
}

#[test]
fn halving_the_grid_step_changes_the_modified_cost_by_under_half_a_percent() {
    let coarse = simulate(&paper(), Strategy::Modified);
    let fine_cfg = paper_edited("step = 0.05", "step = 0.025");
    assert_eq!(fine_cfg.grid.steps, 200);
    let fine = simulate(&fine_cfg, Strategy::Modified);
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
    // |g| ≤ a·√2 = 0.5·√2 for the paper's disturbance, so (b·h)² ≤ 0.125: the
    // paper's figure. The run must report a b within that bound and near it.
    let cfg = paper();
    let h = cfg.grid.sampling_period;
    let run = simulate(&cfg, Strategy::Modified);
    let bh2 = (run.max_disturbance * h).powi(2);
    assert!(bh2 <= 0.125 + 1e-12 && bh2 > 0.12, "(b h)^2 = {bh2}");
    // The prediction error it corrected obeys the bound that |g| ≤ b gives on
    // the double integrator, whose prediction replays exactly the input the
    // fast loop applies: over one period the velocity error is at most b·h
    // and the position error b·h²/2, so |δx₀| ≤ b·h·√(1 + h²/4).
    let bound = bh2.sqrt() * (1.0 + h * h / 4.0).sqrt();
    let err = run.stats.pred_error_max;
    assert!(err <= bound, "|dx0| = {err} > {bound}");
    // And the disturbance is felt: not a vacuous bound.
    assert!(err > 0.5 * bound, "|dx0| = {err} vs {bound}");
}
