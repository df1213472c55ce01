//! The real-time daemon in wall-clock time. These tests take the machine's
//! cores, so they run one at a time (RT_LOCK); each asserts rates and bounds,
//! never "zero misses ever" on a shared VM, except where the fault is the
//! only possible cause.

use crate::alloc_counter;
use crate::common::*;
use crate::run_assert::assert_run;
use rhcd::config::Config;
use rhcd::control::Strategy;
use rhcd::rt::{self, RunOptions, Summary};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// Held by every test that runs the daemon (here and in `lifecycle`).
pub static RT_LOCK: Mutex<()> = Mutex::new(());

struct Run {
    summary: Summary,
    rows: Vec<Vec<f64>>,
}

fn run_daemon(cfg: &Config, seconds: f64, hook: Option<fn(u64)>) -> Run {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("rhcd-daemon-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let record = dir.join(format!("{:x}.csv", rand_name()));
    let opts = RunOptions {
        duration: Some(seconds),
        record: Some(record.clone()),
        hook,
        ..Default::default()
    };
    let summary = rt::run(cfg, &opts, Arc::new(AtomicBool::new(false))).unwrap();
    let text = std::fs::read_to_string(&record).unwrap();
    let rows = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let _ = std::fs::remove_file(record);
    Run { summary, rows }
}

fn rand_name() -> u64 {
    use std::time::{SystemTime, UNIX_EPOCH};
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64
}

/// max |column j| over rows with t in [from, to).
fn window_max(rows: &[Vec<f64>], j: usize, from: f64, to: f64) -> f64 {
    rows.iter()
        .filter(|r| r[0] >= from && r[0] < to)
        .fold(0.0, |m, r| m.max(r[j].abs()))
}

/// The state norm at the end of the run.
fn final_norm(rows: &[Vec<f64>]) -> f64 {
    let last = rows.last().unwrap();
    last[1..5].iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn all_inputs_finite(rows: &[Vec<f64>]) -> bool {
    rows.iter().all(|r| r[5].is_finite() && r[6].is_finite())
}

/// Every applied input finite, and the state back near the origin at the end.
fn assert_recovered(run: &Run, bound: f64) {
    assert!(
        all_inputs_finite(&run.rows),
        "a non-finite input was applied"
    );
    let end = final_norm(&run.rows);
    assert!(end < bound, "final |x| {end}");
}

#[test]
fn daemon_cost_agrees_with_the_simulator() {
    // The first 10 s of the paper's 20: 99.4 % of the cost is accrued by
    // then (simulate: 181.0163 against 182.1678), and the daemon's share of
    // the serial real-time tests stays short.
    let mut cfg = paper();
    cfg.simulation.duration = 10.0;
    cfg.simulation.duration_ticks = 10_000;
    let sim = simulate(&cfg, Strategy::Modified);
    let run = run_daemon(&cfg, 10.0, None);
    let s = run.summary;
    assert_run!(s, s.deadline_misses <= s.intervals_due / 100);
    let rel = (s.cost - sim.cost).abs() / sim.cost;
    assert_run!(
        s,
        rel < 0.05,
        "daemon {} vs simulate {}: {:.2} %",
        s.cost,
        sim.cost,
        100.0 * rel
    );
    // The record is the simulate CSV's layout, one row per tick (set point last).
    assert_eq!(
        run.rows[0],
        vec![0.0, 6.0, 2.0, 5.0, -4.0, 0.0, 0.0, 0.0, 0.0]
    );
    assert_run!(s, run.rows.len() as u64 + s.missed_periods >= s.cycles);
}

static WARM: AtomicU64 = AtomicU64::new(u64::MAX);
static COUNTS_AT_WARM: [AtomicU64; 2] = [AtomicU64::new(0), AtomicU64::new(0)];
static COUNTS_AT_END: [AtomicU64; 2] = [AtomicU64::new(u64::MAX), AtomicU64::new(u64::MAX)];
const WARM_TICK: u64 = 1_500;
const TICKS_WATCHED: u64 = 10_000;

fn watch_allocations(tick: u64) {
    let (a, f) = alloc_counter::this_thread();
    if tick >= WARM_TICK && WARM.load(Ordering::Relaxed) == u64::MAX {
        WARM.store(tick, Ordering::Relaxed);
        COUNTS_AT_WARM[0].store(a, Ordering::Relaxed);
        COUNTS_AT_WARM[1].store(f, Ordering::Relaxed);
    }
    let warm = WARM.load(Ordering::Relaxed);
    if warm != u64::MAX && tick >= warm + TICKS_WATCHED {
        COUNTS_AT_END[0].store(a, Ordering::Relaxed);
        COUNTS_AT_END[1].store(f, Ordering::Relaxed);
    }
}

#[test]
fn the_fast_thread_never_allocates_or_frees_after_warm_up() {
    // 13 s: 1.5 s of warm-up, then at least 10,000 ticks watched while the
    // optimizer publishes a plan every 0.5 s (and NaN plans are rejected, so
    // the rejection path is watched too). The plant delivers 50 samples a
    // second: 19 ticks in 20 carry the last one with the model (the
    // prediction's path), the 20th takes a new one, from which the
    // disturbance estimator learns.
    let x0 = "initial_state = [6.0, 2.0, 5.0, -4.0]";
    let text = std::fs::read_to_string(repo_file("config/paper.toml")).unwrap();
    assert!(text.contains(x0));
    let text = format!(
        "{}\n[faults]\nnan_rate = 0.3\nseed = 3\n[estimator]\nkind = \"disturbance\"\n",
        text.replacen(x0, &format!("{x0}\nstate_rate = 50.0"), 1)
    );
    let cfg = rhcd::config::Config::parse(&text, "paper 50 Hz", &Default::default()).unwrap();
    assert_eq!(cfg.safety.max_sample_age, 60);
    let run = run_daemon(&cfg, 13.0, Some(watch_allocations));
    let (a0, f0) = (
        COUNTS_AT_WARM[0].load(Ordering::Relaxed),
        COUNTS_AT_WARM[1].load(Ordering::Relaxed),
    );
    let (a1, f1) = (
        COUNTS_AT_END[0].load(Ordering::Relaxed),
        COUNTS_AT_END[1].load(Ordering::Relaxed),
    );
    assert_run!(
        run.summary,
        a1 != u64::MAX,
        "fewer than {TICKS_WATCHED} ticks after warm-up"
    );
    assert_eq!(
        (a1 - a0, f1 - f0),
        (0, 0),
        "allocations and frees on the fast thread"
    );
    assert_run!(run.summary, run.summary.intervals_due >= 20);
    assert_run!(
        run.summary,
        run.summary.solver_failures >= 1,
        "the NaN path was exercised"
    );
    // The samples came at 50 Hz and none was stale.
    let rate = run.summary.state_rate_hz;
    assert_run!(run.summary, (45.0..=51.0).contains(&rate));
    assert_run!(run.summary, run.summary.safety_trips == 0);
    assert_run!(run.summary, run.summary.innovation_rms > 0.0);
}

#[test]
fn a_slow_solver_is_counted_late_adopted_and_recovers() {
    // Every solve in [0.5, 3.5) s takes 0.6 s > h: each plan is 0.1 s late.
    // With a limit of one miss, each miss engages the terminal law until the
    // late plan arrives.
    let mut cfg = paper_plus("[faults]\nsolver_delay_ms = 600\nstart = 0.5\nstop = 3.5");
    cfg.control.max_consecutive_misses = 1;
    let run = run_daemon(&cfg, 8.0, None);
    let s = run.summary;
    assert_run!(s, (4..=8).contains(&s.deadline_misses));
    assert_run!(s, s.late_adoptions >= 4);
    assert_run!(s, s.fallbacks >= 4);
    assert_run!(s, s.solve_time_max_us >= 600_000.0);
    assert_recovered(&run, 1.0);
}

#[test]
fn solver_spikes_beyond_h_engage_the_fallback_and_it_recovers() {
    // Every 4th solve takes 1.8 s: three boundaries pass without a plan.
    let cfg = paper_plus("[faults]\nspike_every = 4\nspike_ms = 1800\nstop = 6.0");
    let run = run_daemon(&cfg, 9.0, None);
    let s = run.summary;
    assert_run!(s, s.fallbacks >= 1 && s.max_consecutive_misses >= 3);
    assert!(window_max(&run.rows, 1, 0.0, 9.0) < 20.0);
    assert_recovered(&run, 1.5);
}

#[test]
fn failing_solves_fall_back_and_recover_when_the_fault_stops() {
    let cfg = paper_plus("[faults]\nfailure_rate = 1.0\nstart = 1.0\nstop = 3.0");
    let run = run_daemon(&cfg, 7.0, None);
    let s = run.summary;
    // Requests at 1.0, 1.5, 2.0, 2.5 s fail.
    assert_run!(s, (3..=5).contains(&s.solver_failures));
    assert_run!(s, s.fallbacks >= 1);
    assert_recovered(&run, 1.0);
}

#[test]
fn nan_plans_never_reach_the_plant() {
    let cfg = paper_plus("[faults]\nnan_rate = 1.0\nstart = 1.0\nstop = 3.0");
    let run = run_daemon(&cfg, 7.0, None);
    let s = run.summary;
    assert_run!(s, (3..=5).contains(&s.solver_failures));
    assert_run!(s, s.non_finite_inputs == 0);
    assert_run!(s, s.fallbacks >= 1);
    assert_recovered(&run, 1.0);
}

#[test]
fn sensor_dropout_is_counted_and_the_state_stays_bounded() {
    let cfg = paper_plus("[faults]\nsensor_dropout_rate = 0.5\nstop = 4.0");
    let run = run_daemon(&cfg, 6.0, None);
    let s = run.summary;
    // About half the samples of the first 4 s are lost. A tick counts as
    // stale once more than 3 ticks (3 periods of one state a tick) have run
    // without a new sample: the last 4 samples lost, 1 in 16 of the 4 000
    // ticks (250), or the last 3 (500) when the fast loop reads the plant a
    // tick behind.
    assert_run!(s, (100..1_000).contains(&s.stale_samples));
    assert_recovered(&run, 1.0);
}

#[test]
fn a_dead_sensor_trips_the_safe_state_within_the_sample_age_and_recovers() {
    // Every sample from t = 1 s to 2 s is lost; safety.max_sample_age is
    // 10 ticks and the last input is held 20 ticks (the defaults).
    let cfg = paper_plus("[faults]\nsensor_dropout_rate = 1.0\nstart = 1.0\nstop = 2.0");
    let run = run_daemon(&cfg, 5.0, None);
    let s = run.summary;
    assert_run!(
        s,
        s.last_trip == Some(rhcd::control::TripCause::StaleSample)
    );
    assert_run!(s, s.safety_trips >= 1);
    // About 1 s without samples, less the 10 ticks before the trip, plus the
    // 10 fresh ones needed to leave: within a few ticks of the wall clock.
    // Periods skipped on late wake-ups are not run, so not counted: a CI
    // run here skipped 158 (safe_ticks 922).
    assert_run!(s, s.safe_ticks <= 1_050);
    assert_run!(s, s.safe_ticks + s.missed_periods >= 950);
    assert_run!(s, s.non_finite_inputs == 0);
    // The input is zero from the end of the hold to the end of the dropout.
    assert_eq!(window_max(&run.rows, 5, 1.05, 1.99), 0.0);
    assert_eq!(window_max(&run.rows, 6, 1.05, 1.99), 0.0);
    assert_recovered(&run, 1.0);
}

#[test]
fn boundaries_passed_in_the_safe_state_are_the_trips_misses_not_the_solvers() {
    // Every sample from t = 1 s to 3 s is lost: about four boundaries of
    // h = 0.5 s pass in the safe state, and one more before the first plan
    // requested from a fresh sample is in. The solver met every deadline.
    let cfg = paper_plus("[faults]\nsensor_dropout_rate = 1.0\nstart = 1.0\nstop = 3.0");
    let run = run_daemon(&cfg, 6.0, None);
    let s = run.summary;
    assert_eq!(s.deadline_misses, 0, "{s:?}");
    assert!((3..=6).contains(&s.safe_state_misses), "{s:?}");
    let verdict = s.verdict().to_string();
    assert!(
        verdict.starts_with("degraded: ")
            && verdict.ends_with("1 safety trip recovered (the last for stale_sample)")
            && !verdict.contains("deadline"),
        "{verdict}"
    );
}

/// Starts `rhcd run` on `config` with JSON logs.
#[test]
fn constrained_unicycle_daemon_keeps_inputs_in_u_and_reports_b_h_squared() {
    let cfg = load("config/unicycle-constrained.toml");
    let b = rhcd::assemble::constraints::Constraints::<5, 2>::of(&cfg)
        .input
        .unwrap();
    let run = run_daemon(&cfg, 6.0, None);
    let s = run.summary;
    // Columns: t, x, y, theta, v, omega, F, tau, x1..x4.
    assert!(
        run.rows
            .iter()
            .all(|r| b.contains(&nalgebra::SVector::from([r[6], r[7]]), 0.0))
    );
    assert!(
        run.rows.iter().any(|r| r[6].abs() >= b.hi[0]),
        "F saturates"
    );
    assert_run!(s, s.non_finite_inputs == 0);
    // Proposition 1's figure: |g| ≤ 0.5·√2 for the paper's disturbance, h = 0.5.
    assert_run!(s, s.b_h_squared > 0.1 && s.b_h_squared <= 0.125 + 1e-12);
    assert_run!(s, s.deadline_misses * 100 <= s.intervals_due.max(1) * 10);
    // DDP reports its KKT residuals with every plan; an adopted plan counts
    // as unconverged exactly when its residual is above the tolerance, so
    // the two summary fields agree. (Here a warm solve now and then stops
    // where its expected decrease vanishes, a little short of 1e-4.)
    assert_run!(
        s,
        s.max_kkt_residual.is_finite() && s.max_kkt_residual > 0.0
    );
    assert_run!(
        s,
        (s.unconverged_plans > 0) == (s.max_kkt_residual > rhcd::ocp::KKT_TOLERANCE)
    );
}

/// Ticks the fast loop ran in the dying run (its hook runs once a tick,
/// after the tick's record is handed to the reporter).
static TICKS_BEFORE_DEATH: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Panics on the fast thread at tick 1000 (a thread that dies).
fn die_at_tick_1000(tick: u64) {
    TICKS_BEFORE_DEATH.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    if tick == 1_000 {
        panic!("injected: the fast thread dies");
    }
}

#[test]
fn a_dead_thread_stops_the_daemon_at_once_with_its_record_flushed() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let record = std::env::temp_dir().join(format!("rhcd-dead-{}.csv", std::process::id()));
    let opts = RunOptions {
        duration: Some(10.0),
        record: Some(record.clone()),
        hook: Some(die_at_tick_1000),
        ..Default::default()
    };
    let started = std::time::Instant::now();
    let result = rt::run(&paper(), &opts, Arc::new(AtomicBool::new(false)));
    // It was noticed only at the end of the duration before (and the other
    // threads spun on): now within milliseconds of the panic at t = 1 s.
    assert!(
        started.elapsed().as_secs_f64() < 2.0,
        "{:?}",
        started.elapsed()
    );
    assert!(
        matches!(result, Err(rt::RtError::Panicked("fast loop"))),
        "{result:?}"
    );
    // Every tick the fast loop ran is in the flushed record: as many rows
    // as ticks, whatever periods a loaded machine made it skip (up to 1001).
    let rows = std::fs::read_to_string(&record).unwrap().lines().count() - 1;
    let ran = TICKS_BEFORE_DEATH.load(std::sync::atomic::Ordering::Relaxed) as usize;
    assert_eq!(rows, ran, "{rows} rows for {ran} ticks");
    assert!((900..=1_001).contains(&ran), "{ran} ticks");
    let _ = std::fs::remove_file(record);
}

/// Stalls the fast thread for 3 s at tick 1000 (a thread that hangs).
fn stall_at_tick_1000(tick: u64) {
    if tick == 1_000 {
        std::thread::sleep(std::time::Duration::from_secs(3));
    }
}

#[test]
fn a_stalled_fast_loop_is_noticed_by_its_heartbeat_and_stops_the_daemon() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let opts = RunOptions {
        duration: Some(10.0),
        hook: Some(stall_at_tick_1000),
        ..Default::default()
    };
    let started = std::time::Instant::now();
    let result = rt::run(&paper(), &opts, Arc::new(AtomicBool::new(false)));
    // The stall starts at t = 1 s; the heartbeat has not moved for 1 s at
    // t = 2 s; the stuck thread is left behind after 0.5 s more.
    let elapsed = started.elapsed().as_secs_f64();
    assert!((1.9..2.9).contains(&elapsed), "{elapsed} s");
    assert!(
        matches!(
            result,
            Err(rt::RtError::Tripped(
                rhcd::control::TripCause::StalledThread
            ))
        ),
        "{result:?}"
    );
}
