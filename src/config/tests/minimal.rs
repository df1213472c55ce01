//! A minimal file takes the declared defaults, and values are kept as written.

use super::*;
use crate::config::keys as k;

#[test]
fn minimal_file_takes_the_documented_defaults() {
    let cfg = parse(MINIMAL).unwrap();
    assert_eq!(cfg.model, ModelKind::DoubleIntegrator);
    assert_eq!(cfg.plant.substeps, k::plant::SUBSTEPS.value());
    assert_eq!(cfg.disturbance, Disturbance::None);
    assert_eq!(cfg.grid.tick_period, k::control::TICK.value());
    assert_eq!(
        (
            cfg.grid.steps,
            cfg.grid.ticks_per_step,
            cfg.grid.ticks_per_interval
        ),
        (100, 50, 500)
    );
    assert_eq!(
        cfg.control.max_consecutive_misses,
        k::control::MAX_CONSECUTIVE_MISSES.value()
    );
    assert_eq!(cfg.simulation.duration, k::simulation::DURATION.value());
    assert_eq!(cfg.simulation.duration_ticks, 20_000);
    assert_eq!(
        cfg.simulation.plan_delay_ticks,
        k::simulation::PLAN_DELAY_TICKS.value()
    );
    assert!(cfg.reference.waypoints().is_empty() && cfg.constraints.input.is_none());
    let rt = cfg.realtime;
    assert_eq!(
        (rt.pin, rt.fast_core, rt.plant_core, rt.optimizer_core),
        (
            k::realtime::PIN.value(),
            k::realtime::FAST_CORE.value(),
            k::realtime::PLANT_CORE.value(),
            k::realtime::OPTIMIZER_CORE.value()
        )
    );
    assert_eq!(
        (rt.fast_priority, rt.plant_priority, rt.optimizer_priority),
        (
            k::realtime::FAST_PRIORITY.value(),
            k::realtime::PLANT_PRIORITY.value(),
            k::realtime::OPTIMIZER_PRIORITY.value()
        )
    );
    assert_eq!(
        (rt.mlockall, rt.spin_ns, rt.timer_slack_ns),
        (
            k::realtime::MLOCKALL.value(),
            0,
            k::realtime::TIMER_SLACK_NS.value()
        )
    );
    let f = cfg.faults;
    assert_eq!(
        (f.solver_delay, f.failure_rate, f.start, f.seed),
        (0.0, 0.0, 0.0, k::faults::SEED.value())
    );
    assert!(f.stop.is_infinite());
    assert_eq!(cfg.summary_interval, k::report::SUMMARY_INTERVAL.value());
}

#[test]
fn values_are_kept_as_written_never_coerced() {
    // A timer slack of 0 means "leave the thread's slack as it is".
    let cfg = with("[realtime]\ntimer_slack_ns = 0").unwrap();
    assert_eq!(cfg.realtime.timer_slack_ns, 0);
    let cfg = with("[realtime]\nspin_us = 12.5").unwrap();
    assert_eq!(cfg.realtime.spin_ns, 12_500);
}
