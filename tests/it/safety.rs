//! The fast loop's safe state, the terminal law that follows r(t), and no
//! silent u = 0, driven tick by tick in virtual time so that each number is
//! exact (the daemon's tests show the same in wall-clock time).

use crate::common::*;
use nalgebra::{SVector, Vector2, Vector4};
use rhcd::assemble::{Design, design, paper};
use rhcd::config::Config;
use rhcd::control::{FastLoop, Mode, Plan, TripCause};

const SAFETY: &str = "[safety]\nmax_sample_age = 0.01\nhold = 0.02\nrecovery = 0.01";

/// The paper controller's fast loop for `cfg`, and the design it uses.
fn fast_loop(cfg: &Config) -> (FastLoop<4, 2>, Design) {
    let d = design(cfg).unwrap();
    (FastLoop::new(paper::paper_loop_config(cfg, &d)), d)
}

/// One closed-loop tick record: the input applied and the loop's mode.
struct Tick {
    u: Vector2<f64>,
    mode: Mode,
}

/// The paper's controller on its plant, with the sensor frozen (no new
/// sample) for ticks in `dropout`; returns every tick and the fast loop.
fn run_with_dropout(
    cfg: &Config,
    ticks: u64,
    dropout: std::ops::Range<u64>,
) -> (Vec<Tick>, FastLoop<4, 2>, Vector4<f64>) {
    let mut parts = paper::parts(cfg).unwrap();
    let grid = cfg.grid;
    let mut fast = FastLoop::new(parts.loop_config.clone());
    let mut pending: Vec<(u64, Box<Plan<4, 2>>)> = Vec::new();
    let (mut x_seen, mut seen_at) = (parts.plant.measure(), 0);
    let mut out = Vec::new();
    for n in 0..ticks {
        if !dropout.contains(&n) {
            (x_seen, seen_at) = (parts.plant.measure(), n);
        }
        if let Some(i) = pending.iter().position(|(due, _)| *due <= n) {
            let (_, plan) = pending.remove(i);
            fast.offer(plan);
        }
        let (u, _) = fast.tick_sampled(n, &x_seen, n == seen_at);
        if n % grid.ticks_per_interval == 0 {
            let req = fast.request(n, x_seen);
            let mut plan = Box::new(Plan::new(&grid));
            parts.planner.plan(&req, &mut plan, &|| false).unwrap();
            pending.push((parts.planner.plan_start(&req), plan));
        }
        out.push(Tick {
            u,
            mode: fast.state().mode,
        });
        parts.plant.advance(grid.time(n), grid.tick_period, &u);
    }
    let x = parts.plant.measure();
    (out, fast, x)
}

#[test]
fn a_stale_sensor_trips_the_safe_state_holds_then_zeroes_and_recovers() {
    let cfg = paper_plus(SAFETY);
    // No sample from tick 1001 to 1999: the last fresh one is tick 1000.
    let (ticks, fast, x_end) = run_with_dropout(&cfg, 20_000, 1_001..2_000);
    let s = fast.stats();
    assert_eq!(s.safety_trips, 1, "{s:?}");
    assert_eq!(s.last_trip, Some(TripCause::StaleSample));
    // The sample is 11 ticks old at tick 1011: the first tick past the limit.
    assert_eq!(ticks[1010].mode, Mode::Plan);
    assert_eq!(ticks[1011].mode, Mode::Safe);
    // The last input before the trip is held for 20 ticks, then u = 0.
    let held = ticks[1010].u;
    assert!(held.norm() > 0.0);
    for t in &ticks[1011..1031] {
        assert_eq!(t.u, held);
    }
    for t in &ticks[1031..2000] {
        assert_eq!(t.u, Vector2::zeros());
    }
    // Samples return at tick 2000: ten fresh ones end the safe state (at
    // tick 2009), and the terminal law acts on the actual state until a plan
    // requested from a fresh sample is adopted. The plan requested at tick
    // 1500 from the frozen sample is discarded; the one requested at tick
    // 2000, the first fresh sample, is adopted at its start, tick 2500.
    assert_eq!(ticks[2008].mode, Mode::Safe);
    assert_eq!(ticks[2009].mode, Mode::Fallback);
    assert_eq!(s.safe_ticks, 2009 - 1011);
    assert_eq!(s.stale_plans, 1, "{s:?}");
    assert_eq!(ticks[2499].mode, Mode::Fallback);
    assert_eq!(ticks[2500].mode, Mode::Plan);
    assert!(ticks.iter().all(|t| t.u.iter().all(|v| v.is_finite())));
    // Regulated again: at 20 s as far from the origin as the run without the
    // dropout (0.2091 both, here), to 0.01.
    let (_, _, x_free) = run_with_dropout(&cfg, 20_000, 0..0);
    assert!(
        (x_end.norm() - x_free.norm()).abs() < 0.01,
        "final |x| {} vs {} without the dropout",
        x_end.norm(),
        x_free.norm()
    );
}

#[test]
fn without_a_miss_limit_no_plan_at_all_still_ends_u_zero_at_the_first_due_plan() {
    let mut cfg = paper();
    cfg.control.max_consecutive_misses = 0;
    let (mut fast, d) = fast_loop(&cfg);
    let x = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);
    let mut us = Vec::new();
    for n in 0..1_000 {
        us.push(fast.tick(n, &x).0);
    }
    // u = 0 on the first interval (Algorithm 1, step a) …
    assert!(us[..500].iter().all(|u| *u == Vector2::zeros()));
    // … then, no plan having come, the terminal law u = −K(x − r), r = 0.
    assert_eq!(fast.stats().fallbacks, 1);
    assert_eq!(fast.state().mode, Mode::Fallback);
    let want = -(d.lqr_gain * x);
    assert!((us[500] - want).norm() < 1e-12, "{} vs {want}", us[500]);
}

#[test]
fn the_terminal_law_follows_the_reference_as_it_moves() {
    let cfg = paper_plus("[reference]\nwaypoints = [[1.0, 0.0], [3.0, -2.0]]\ndwell = 1.0");
    let (mut fast, d) = fast_loop(&cfg);
    let x = SVector::<f64, 4>::from([0.5, 0.1, 0.2, -0.1]);
    let mut us = Vec::new();
    for n in 0..1_600 {
        us.push(fast.tick(n, &x).0);
    }
    // No plan ever: the fallback took over at the third missed boundary (1.5 s).
    assert_eq!(fast.state().mode, Mode::Fallback);
    // At t = 1.5 s the set point is the second waypoint (3, −2), not the
    // first one held at the start: u = −K(x − r(t)), computed by hand here.
    let r = SVector::<f64, 4>::from([3.0, 0.0, -2.0, 0.0]);
    let want = -(d.lqr_gain * (x - r));
    assert!((us[1_500] - want).norm() < 1e-12, "{} vs {want}", us[1_500]);
    let first = SVector::<f64, 4>::from([1.0, 0.0, 0.0, 0.0]);
    assert!((us[1_500] + d.lqr_gain * (x - first)).norm() > 1.0);
}

#[test]
fn a_non_finite_state_is_a_fatal_trip_with_zero_input() {
    let cfg = paper();
    let (mut fast, _) = fast_loop(&cfg);
    let x = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);
    for n in 0..10 {
        fast.tick(n, &x);
    }
    let nan = SVector::<f64, 4>::from([f64::NAN, 2.0, 5.0, -4.0]);
    let (u, _) = fast.tick(10, &nan);
    assert_eq!(u, Vector2::zeros());
    assert_eq!(fast.stats().last_trip, Some(TripCause::NonFiniteState));
    assert!(TripCause::NonFiniteState.is_fatal());
    // Finite samples afterwards do not end a fatal trip.
    for n in 11..100 {
        assert_eq!(fast.tick(n, &x).0, Vector2::zeros());
    }
    assert_eq!(fast.state().mode, Mode::Safe);
}

#[test]
fn boundaries_skipped_by_a_late_wake_up_are_each_a_miss() {
    // The daemon's fast loop skips the periods it slept through (a SIGSTOP,
    // a stall). From tick 400 it next runs at tick 2600: the boundaries at
    // 500, 1000, 1500, 2000 and 2500 passed without a plan.
    let cfg = paper();
    let (mut fast, _) = fast_loop(&cfg);
    let x = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);
    for n in 0..=400 {
        fast.tick(n, &x);
    }
    assert_eq!(fast.stats().deadline_misses, 0);
    fast.tick(2_600, &x);
    let s = fast.stats();
    assert_eq!(s.deadline_misses, 5, "{s:?}");
    assert_eq!(s.max_consecutive_misses, 5);
    // Three or more in a row engage the terminal law.
    assert_eq!(fast.state().mode, Mode::Fallback);
    assert_eq!(s.fallbacks, 1);
}

#[test]
fn a_machine_stall_is_not_taken_for_a_dead_sensor() {
    // The whole machine stalls for 25 ms (seen once in CI): the fast loop,
    // first to run after it, still holds the sample of tick 1000 at tick
    // 1025, then the plant catches up. Staleness counts ticks the fast loop
    // ran, so this is one tick without a new sample, not 25.
    let (mut fast, _) = fast_loop(&paper_plus(SAFETY));
    let x = SVector::<f64, 4>::from([6.0, 2.0, 5.0, -4.0]);
    for n in 0..=1_000 {
        fast.tick_sampled(n, &x, true);
    }
    fast.tick_sampled(1_025, &x, false);
    for n in 1_026..1_100 {
        fast.tick_sampled(n, &x, true);
    }
    assert_eq!(fast.stats().safety_trips, 0, "{:?}", fast.stats());
    // Eleven ticks run without a new sample do trip.
    for n in 1_100..1_111 {
        fast.tick_sampled(n, &x, false);
    }
    assert_eq!(fast.stats().last_trip, Some(TripCause::StaleSample));
}

#[test]
fn a_plan_whose_propagation_is_not_finite_is_caught_where_it_is_read() {
    // Adoption checks x*, u* and the gains K (on the fast thread, in about
    // 0.3 µs for this plan); the Aᵢ, Bᵢ that propagate δx are read only as
    // the loop reaches step i, and a non-finite input from them is a plan
    // rejected there: the terminal law takes over and no NaN leaves.
    let cfg = paper();
    let mut parts = paper::parts(&cfg).unwrap();
    let grid = cfg.grid;
    let mut fast = FastLoop::new(parts.loop_config.clone());
    let x = parts.plant.measure();
    let req = fast.request(0, x);
    let mut plan = Box::new(Plan::new(&grid));
    parts.planner.plan(&req, &mut plan, &|| false).unwrap();
    let start = parts.planner.plan_start(&req);
    let step = grid.ticks_per_step;
    // Step 2's A: its δx is NaN from the start of step 3.
    plan.gains.a[2][(0, 1)] = f64::NAN;
    for n in 0..start {
        fast.tick(n, &x);
    }
    fast.offer(plan);
    for n in start..start + 3 * step {
        let u = fast.tick(n, &x).0;
        assert!(u.iter().all(|v| v.is_finite()), "tick {n}: {u}");
        assert_eq!(fast.state().mode, Mode::Plan, "tick {n}");
    }
    assert_eq!(fast.stats().rejected_plans, 0);
    let u = fast.tick(start + 3 * step, &x).0;
    assert!(u.iter().all(|v| v.is_finite()), "{u}");
    assert_eq!(fast.state().mode, Mode::Fallback);
    assert_eq!(fast.stats().rejected_plans, 1);
    assert_eq!(fast.stats().safety_trips, 0);
}
