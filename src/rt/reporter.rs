//! The reporter thread: the only thread that logs. It drains the fast loop's
//! records and the optimizer's solve records, keeps the histograms, writes
//! `--record`, and emits the summaries.

use super::component::{Component, Ended, Ends};
use super::handoff::{LinkCounters, Report, ReporterCommand, SolveRecord, ThreadStats, TickRecord};
use super::stats::{Durations, Link, Summary};
use crate::config::{RealtimeSpec, Role};
use crate::control::{Grid, LoopStats, TripCause};
use crate::csv::CsvFile;
use crate::os::clock::{now_ns, sleep_ns};
use crate::os::{rss_kib, rss_peak_kib};
use crate::score::ClosedLoopCost;
use crossbeam_channel::Receiver;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// How often the reporter drains, ns.
const DRAIN_NS: u64 = 5_000_000;
/// At most one fallback warning per this many ns.
const WARN_EVERY_NS: u64 = 1_000_000_000;

/// Everything the reporter owns.
pub struct Reporter<const NX: usize, const NU: usize> {
    /// What is logged of the trips and their recoveries.
    pub trips: super::trip_log::TripLog,
    /// Records of the fast loop.
    pub reports: rtrb::Consumer<Report<NX, NU>>,
    /// Records of the optimizer.
    pub solves: Receiver<SolveRecord>,
    /// Where `--record` goes.
    pub record: Option<CsvFile>,
    /// The closed-loop cost's integrand.
    pub cost: ClosedLoopCost<NX, NU>,
    /// The model's output point, for the tracking error.
    pub point: crate::control::OutputMap<NX>,
    /// The time grid (tick period; h for Proposition 1's (b·h)²; ticks per
    /// interval for `intervals_due`).
    pub grid: Grid,
    /// Seconds between periodic summaries.
    pub summary_interval: f64,
    /// The first tick a plan is due (for `intervals_due`).
    pub first_due_tick: u64,
    /// The cold solve made before tick 0: its time (µs) and iterations.
    pub first_solve: (f64, u64),
    /// Set by the supervisor when a thread died or stalled: a trip the fast
    /// loop cannot see.
    pub thread_trip: Arc<parking_lot::Mutex<Option<TripCause>>>,
    /// Set from outside (SIGUSR1): log a summary now.
    pub summary_now: Arc<AtomicBool>,
    /// Records the fast loop had no room for in the ring.
    pub dropped_reports: Arc<AtomicU64>,
    /// The link's counters, with an external plant.
    pub link: Option<Arc<LinkCounters>>,
    /// From the control socket and reloads.
    pub commands: Receiver<ReporterCommand>,
    /// Each periodic summary is offered here too (the ROS 2 link's
    /// diagnostics); a full channel skips it.
    pub summaries: Option<crossbeam_channel::Sender<Summary>>,
}

#[derive(Default)]
struct State {
    latency: Durations,
    exec: Durations,
    /// Tick records drained: the ticks run, fresher than the fast loop's
    /// counters, which come once an interval.
    ticks_seen: u64,
    solve: Durations,
    age: Durations,
    fast: LoopStats,
    thread: ThreadStats,
    optimizer_failures: u64,
    non_finite: u64,
    cost: f64,
    last_tick: Option<u64>,
    last_stage: f64,
    max_disturbance: f64,
    max_stage: f64,
    tracking: crate::sim::TrackingError,
    record_errors: u64,
    /// The set point (x, y) of the latest tick recorded: what the fast loop
    /// regulated to, as the record's `r_x, r_y`.
    set_point: [f64; 2],
    /// The measured state of the latest tick recorded (empty before the
    /// first; its room is taken once).
    state: Vec<f64>,
}

impl<const NX: usize, const NU: usize> Reporter<NX, NU> {
    /// The reporter as a component: beside the optimizer, at the normal
    /// scheduler, started first and ended last (with the final summary).
    pub fn component(self, rt: &RealtimeSpec) -> Component<NX, NU> {
        Component {
            thread: "rhcd-reporter",
            seat: rt.seat("reporter", Role::Background),
            vital: true,
            ends: Ends::Last,
            body: Box::new(move |stop| Ended::Summary(self.run(stop))),
        }
    }

    fn tick(&mut self, s: &mut State, rec: &TickRecord<NX, NU>) {
        s.ticks_seen += 1;
        s.latency.record(rec.latency_ns);
        s.exec.record(rec.exec_ns);
        if rec.plan_age_ns > 0 {
            s.age.record(rec.plan_age_ns);
        }
        if !rec.u.iter().all(|v| v.is_finite()) {
            s.non_finite += 1;
        }
        let t = self.grid.time(rec.tick);
        s.max_disturbance = s.max_disturbance.max(rec.max_disturbance);
        // Each tick's input is held until the next recorded tick (skipped
        // periods included); the last one for one period.
        // A non-finite stage is a fatal trip's state: the cost stays the one
        // up to it (the run ends there), not NaN.
        let stage = (self.cost)(&rec.x, &rec.reference, &rec.u);
        if let Some(last) = s.last_tick.filter(|_| stage.is_finite()) {
            s.cost += s.last_stage * rec.tick.saturating_sub(last) as f64 * self.grid.tick_period;
        }
        s.last_stage = if stage.is_finite() { stage } else { 0.0 };
        s.max_stage = s.max_stage.max(s.last_stage);
        let p = (self.point)(&rec.x);
        s.tracking
            .observe((p[0] - rec.reference[0]).hypot(p[2] - rec.reference[2]));
        s.last_tick = Some(rec.tick);
        s.set_point = [rec.reference[0], rec.reference[2]];
        s.state.clear();
        s.state.extend_from_slice(rec.x.as_slice());
        if let Some(w) = self.record.as_mut() {
            // t, the state, the input, the plant's own values, the set point.
            w.row(
                std::iter::once(t).chain(
                    rec.x
                        .iter()
                        .chain(rec.u.iter())
                        .chain(&rec.own[..rec.own_len])
                        .chain([&rec.reference[0], &rec.reference[2]])
                        .copied(),
                ),
            );
            if let Some(e) = w.error() {
                let e = e.to_string();
                self.record_failed(s, &e);
            }
        }
    }

    /// A write to the record failed (a full disk, a closed pipe): recording
    /// stops, with one error, and control goes on.
    fn record_failed(&mut self, s: &mut State, e: &str) {
        s.record_errors += 1;
        self.record = None;
        tracing::error!(error = %e, "cannot write the record; recording stopped, control goes on");
    }

    fn summary(&self, s: &State, started: u64) -> Summary {
        let f = &s.fast;
        let thread_trip = *self.thread_trip.lock();
        let last = s.last_tick.unwrap_or(0);
        let intervals_due = if last >= self.first_due_tick {
            (last - self.first_due_tick) / self.grid.ticks_per_interval + 1
        } else {
            0
        };
        Summary {
            cycles: f.cycles.max(s.ticks_seen),
            t_s: self.grid.time(last),
            tick_period_us: self.grid.tick_period * 1e6,
            deadline_misses: f.deadline_misses,
            safe_state_misses: f.safe_state_misses,
            intervals_due,
            max_consecutive_misses: f.max_consecutive_misses,
            late_adoptions: f.late_adoptions,
            fallbacks: f.fallbacks,
            solver_failures: f.rejected_plans + s.optimizer_failures,
            loop_latency_p50_us: s.latency.quantile_us(0.5),
            loop_latency_p99_us: s.latency.quantile_us(0.99),
            loop_latency_p999_us: s.latency.quantile_us(0.999),
            loop_latency_max_us: s.latency.max_us(),
            loop_exec_p99_us: s.exec.quantile_us(0.99),
            loop_exec_max_us: s.exec.max_us(),
            solve_time_p50_us: s.solve.quantile_us(0.5),
            solve_time_p99_us: s.solve.quantile_us(0.99),
            solve_time_max_us: s.solve.max_us(),
            first_solve_us: self.first_solve.0,
            first_solve_iterations: self.first_solve.1,
            plan_age_p50_us: s.age.quantile_us(0.5),
            plan_age_max_us: s.age.max_us(),
            pred_error_max: f.pred_error_max,
            missed_periods: s.thread.missed_periods,
            stale_samples: s.thread.stale_samples,
            state_rate_hz: {
                let run = (f.cycles + s.thread.missed_periods) as f64 * self.grid.tick_period;
                if run > 0.0 {
                    s.thread.new_samples as f64 / run
                } else {
                    0.0
                }
            },
            dropped_reports: self.dropped_reports.load(Ordering::Relaxed),
            non_finite_inputs: s.non_finite,
            safety_trips: f.safety_trips + u64::from(thread_trip.is_some()),
            last_trip: thread_trip.or(f.last_trip),
            safe_ticks: f.safe_ticks,
            safe_since_s: f.safe_since.map(|k| self.grid.time(k)),
            recovered_trips: f.recoveries,
            record_errors: s.record_errors,
            cost: s.cost + s.last_stage * self.grid.tick_period,
            b_h_squared: (s.max_disturbance * self.grid.sampling_period).powi(2),
            max_stage_cost: s.max_stage,
            tracking_error_rms: s.tracking.rms,
            tracking_error_max: s.tracking.max,
            rss_kib: rss_kib().unwrap_or(0),
            rss_peak_kib: rss_peak_kib().unwrap_or(0),
            elapsed_s: (now_ns() - started) as f64 / 1e9,
            unconverged_plans: f.unconverged_plans,
            max_kkt_residual: f.max_kkt_residual,
            max_state_crossing: f.max_state_crossing,
            max_constraint_crossing: f.max_constraint_crossing,
            disturbance_estimate_0: f.estimator.disturbance[0],
            disturbance_estimate_1: f.estimator.disturbance[1],
            innovation_rms: f.estimator.innovation_rms,
            r_x: s.set_point[0],
            r_y: s.set_point[1],
            rate_key: self.trips.rate_key(),
            ..self.link_summary(f)
        }
    }

    /// The link's fields of the summary (zero without an external plant).
    fn link_summary(&self, f: &LoopStats) -> Summary {
        let Some(c) = &self.link else {
            return Summary::default();
        };
        let rtt = c.rtt.lock();
        let rejected = c.rejected.load(Ordering::Relaxed);
        let link = Summary {
            link: if c.ros2 { Link::Ros2 } else { Link::Udp },
            link_losses: f.stale_trips,
            link_send_errors: c.send_errors.load(Ordering::Relaxed),
            ..Summary::default()
        };
        if c.ros2 {
            Summary {
                ros2_messages_in: c.messages_in.load(Ordering::Relaxed),
                ros2_rejected: rejected,
                ros2_goals_superseded: c.goals_superseded.load(Ordering::Relaxed),
                ros2_round_trip_p50_us: rtt.quantile_us(0.5),
                ros2_round_trip_p99_us: rtt.quantile_us(0.99),
                ..link
            }
        } else {
            Summary {
                rejected_datagrams: rejected,
                out_of_order: c.out_of_order.load(Ordering::Relaxed),
                link_rtt_p50_us: rtt.quantile_us(0.5),
                link_rtt_p99_us: rtt.quantile_us(0.99),
                ..link
            }
        }
    }

    fn drain(&mut self, s: &mut State, last_warn: &mut u64) {
        while let Ok(report) = self.reports.pop() {
            match report {
                Report::Tick(rec) => self.tick(s, &rec),
                Report::Stats(fast, thread) => {
                    let now = now_ns();
                    self.trips.stats(&fast, &thread, now);
                    // A recovery hands over to the terminal law: its line
                    // says so, and is not a fallback for want of a plan.
                    let fallbacks = fast.fallbacks - s.fast.fallbacks;
                    let recoveries = fast.recoveries - s.fast.recoveries;
                    if fallbacks > recoveries && now >= *last_warn + WARN_EVERY_NS {
                        *last_warn = now;
                        tracing::warn!(
                            fallbacks = fast.fallbacks,
                            consecutive_misses = fast.consecutive_misses,
                            "no usable plan: terminal law u = -K(x - r) engaged until the next valid plan"
                        );
                    }
                    s.fast = fast;
                    s.thread = thread;
                }
            }
        }
        self.trips.flush(now_ns(), false);
        for rec in self.solves.try_iter() {
            s.solve.record(rec.solve_ns);
            if !rec.ok {
                s.optimizer_failures += 1;
            }
        }
    }

    /// Runs until `stop` (set after the other threads have ended), then drains
    /// what is left, flushes the record and returns the final summary.
    pub fn run(mut self, stop: &AtomicBool) -> Summary {
        let started = now_ns();
        let mut s = State::default();
        let mut last_warn = 0;
        let mut every = (self.summary_interval * 1e9) as u64;
        let mut next_summary = started + every;
        while !stop.load(Ordering::Acquire) {
            sleep_ns(DRAIN_NS);
            self.drain(&mut s, &mut last_warn);
            if now_ns() >= next_summary {
                // One summary however late, the next on the schedule.
                while next_summary <= now_ns() {
                    next_summary += every;
                }
                let summary = self.summary(&s, started);
                summary.emit("periodic");
                if let Some(to) = &self.summaries {
                    let _ = to.try_send(summary);
                }
                super::notify::status(&summary.status_line());
            }
            if self.summary_now.swap(false, Ordering::AcqRel) {
                self.summary(&s, started).emit("requested");
            }
            for c in self.commands.try_iter() {
                match c {
                    ReporterCommand::Summary(reply) => {
                        let _ = reply.try_send(self.summary(&s, started));
                    }
                    ReporterCommand::Interval(seconds) => {
                        // The schedule is kept: the next summary is the new
                        // interval after the last one (or at once when that
                        // has passed), so that a reload never pushes it off.
                        let last = next_summary - every;
                        every = ((seconds * 1e9) as u64).max(1);
                        next_summary = last + every;
                    }
                    ReporterCommand::Now(reply) => {
                        let now = (!s.state.is_empty()).then(|| (s.state.clone(), s.set_point));
                        let _ = reply.try_send(now);
                    }
                }
            }
        }
        self.drain(&mut s, &mut last_warn);
        self.trips.flush(now_ns(), true);
        if let Some(w) = self.record.take()
            && let Err(e) = w.finish()
        {
            self.record_failed(&mut s, &e.to_string());
        }
        let summary = self.summary(&s, started);
        summary.emit("final");
        summary
    }
}
