//! The deadline ladder (docs/design.md, "The deadline ladder") in virtual time: plans arriving late.

use crate::common::*;
use rhcd::control::Strategy;

fn with_delay(ticks: u64, max_misses: u32) -> rhcd::sim::SimReport {
    let mut cfg = paper();
    cfg.simulation.plan_delay_ticks = ticks;
    cfg.control.max_consecutive_misses = max_misses;
    simulate(&cfg, Strategy::Modified)
}

fn final_norm(run: &rhcd::sim::SimReport) -> f64 {
    run.final_norm()
}

#[test]
fn a_late_plan_is_counted_and_adopted_at_the_current_offset() {
    let on_time = with_delay(0, 3);
    let late = with_delay(20, 3);
    // 40 intervals in 20 s; plans are due from t₁ on: 39 boundaries.
    assert_eq!(late.stats.deadline_misses, 39);
    assert_eq!(late.stats.late_adoptions, 39);
    assert_eq!(late.stats.max_consecutive_misses, 1);
    assert_eq!(late.stats.fallbacks, 0);
    assert_eq!(on_time.stats.deadline_misses, 0);
    // Still regulated: the held plan is corrected around its current offset.
    assert!(final_norm(&late) < 0.5, "final |x| {}", final_norm(&late));
    assert!(
        late.cost < 1.1 * on_time.cost,
        "{} vs {}",
        late.cost,
        on_time.cost
    );
}

#[test]
fn too_many_consecutive_misses_fall_back_to_the_terminal_law_and_return() {
    // Plans arrive 3.5 intervals late: three boundaries pass without a new plan.
    let run = with_delay(1750, 3);
    assert!(run.stats.fallbacks >= 1, "{:?}", run.stats);
    // The first plan, due at t₁ = 0.5 s, arrives at 2.25 s: the boundaries at
    // 0.5, 1, 1.5 and 2 s pass without it (the third starts the fallback).
    assert_eq!(run.stats.max_consecutive_misses, 4);
    // Each late plan is adopted, leaving the fallback.
    assert!(run.stats.late_adoptions >= 30, "{:?}", run.stats);
    assert!(final_norm(&run) < 1.0, "final |x| {}", final_norm(&run));
}

#[test]
fn a_held_plan_whose_horizon_runs_out_falls_back() {
    // No miss limit; plans 5.2 s late outlive their 5 s horizon before the
    // next one arrives.
    let run = with_delay(5200, 0);
    assert!(run.stats.fallbacks >= 1, "{:?}", run.stats);
    assert!(
        run.trace
            .column("u1")
            .unwrap()
            .iter()
            .all(|u| u.is_finite())
    );
    assert!(final_norm(&run) < 1.0, "final |x| {}", final_norm(&run));
}
