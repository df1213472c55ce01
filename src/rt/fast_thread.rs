//! The fast control-loop thread.
//!
//! Per tick: read the newest sample, take published plans, run the fast-loop
//! component, hand the input to the actuator, and hand a record to the
//! reporter. It never blocks, allocates, frees, logs or takes a lock: the
//! sample passes through a triple buffer, the input through a triple buffer
//! (in-process plant) or one non-blocking send (the link), plans and records
//! through wait-free SPSC rings, and every plan box it lets go of goes back
//! to the optimizer.

use super::actuator::Actuator;
use super::component::{Component, Ended, Ends};
use super::handoff::{Live, Progress, Report, Sample, ThreadStats, TickRecord};
use super::timing::Timing;
use crate::config::{FaultSpec, RealtimeSpec, Role};
use crate::control::{FastLoop, Plan, Request};
use crate::os::clock::{self, now_ns, sleep_until};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A plan box travelling back to the optimizer.
type PlanBox<const NX: usize, const NU: usize> = Box<Plan<NX, NU>>;

/// Everything the fast thread owns.
pub struct FastThread<const NX: usize, const NU: usize> {
    /// The control component.
    pub fast: FastLoop<NX, NU>,
    /// Newest plant sample.
    pub sensor: triple_buffer::Output<Sample<NX>>,
    /// Where the input goes: the in-process plant, or the link.
    pub actuator: Box<dyn Actuator<NX, NU>>,
    /// Published plans.
    pub plans: rtrb::Consumer<PlanBox<NX, NU>>,
    /// Plan boxes handed back for reuse (capacity ≥ all boxes in the system).
    pub retired: rtrb::Producer<PlanBox<NX, NU>>,
    /// Requests to the optimizer, one per interval.
    pub requests: rtrb::Producer<Request<NX>>,
    /// Records for the reporter.
    pub reports: rtrb::Producer<Report<NX, NU>>,
    /// The time base.
    pub timing: Timing,
    /// Busy-wait before each deadline, ns.
    pub spin_ns: u64,
    /// Called with each tick number after the input is written (tests use it
    /// to watch the thread's allocations); must not block.
    pub hook: Option<fn(u64)>,
    /// Raised on a fatal safety trip, for the supervisor.
    pub fatal: Arc<AtomicBool>,
    /// Records the reporter had no room for: counted beside the ring, not
    /// through it, so that a full ring cannot lose its own count.
    pub dropped_reports: Arc<AtomicU64>,
    /// The tick last run, for the supervisor's liveness check.
    pub heartbeat: Arc<AtomicU64>,
    /// What the supervisor's watchdog reads: new samples, plans, the stop.
    pub progress: Arc<Progress>,
    /// An injected stall (`faults.fast_stall_ms`): at this tick, for this
    /// many ns, once.
    pub stall: Option<(u64, u64)>,
    /// Safety limits and faults reloaded while running, read at each
    /// interval boundary.
    pub live: triple_buffer::Output<Live>,
}

/// The stall `faults` injects, ticks of `tick_period` s: (first tick, ns).
pub fn stall_of(faults: &FaultSpec, tick_period: f64) -> Option<(u64, u64)> {
    (faults.fast_stall > 0.0).then(|| {
        (
            (faults.start / tick_period).ceil() as u64,
            (faults.fast_stall * 1e9) as u64,
        )
    })
}

impl<const NX: usize, const NU: usize> FastThread<NX, NU> {
    /// The fast loop as a component: on its core, at its priority, joined
    /// first; it hands the control component back to be freed there.
    pub fn component(self, rt: &RealtimeSpec) -> Component<NX, NU> {
        Component {
            thread: "rhcd-fast",
            seat: rt.seat("fast loop", Role::Fast),
            vital: true,
            ends: Ends::OnHalt { join: 0 },
            body: Box::new(move |stop| Ended::FastLoop(self.run(stop))),
        }
    }

    fn give_back(&mut self, plan: PlanBox<NX, NU>) {
        if let Err(rtrb::PushError::Full(plan)) = self.retired.push(plan) {
            // Unreachable by the ring's capacity; leaking beats freeing here.
            std::mem::forget(plan);
        }
    }

    /// Takes reloaded safety limits and faults, if any: a wait-free look at
    /// a triple buffer. A changed stall is armed anew.
    fn reload_live(&mut self, grid: &crate::control::Grid) {
        let before = *self.live.output_buffer();
        if self.live.update() {
            let live = *self.live.output_buffer();
            self.fast.set_safety(live.safety);
            let stall = stall_of(&live.faults, grid.tick_period);
            if stall != stall_of(&before.faults, grid.tick_period) {
                self.stall = stall;
            }
        }
    }

    /// Runs until `stop`; returns the component (and its plan buffers) so
    /// that they are freed by the caller, off the fast thread.
    pub fn run(mut self, stop: &AtomicBool) -> FastLoop<NX, NU> {
        let grid = self.fast.loop_config().grid;
        let mut extra = ThreadStats::default();
        let mut last_interval = None;
        let mut last_sample = None;
        let mut n = 0u64;
        let mut new_samples = 0u64;
        while !stop.load(Ordering::Relaxed) {
            if let Some((at, ns)) = self.stall
                && n >= at
            {
                // The injected fault: this thread stops ticking for a while.
                self.stall = None;
                clock::sleep_ns(ns);
            }
            let deadline = self.timing.fast_deadline(n);
            sleep_until(deadline, self.spin_ns);
            let wake = now_ns();
            let sample = *self.sensor.read();
            while let Ok(plan) = self.plans.pop() {
                if let Some(displaced) = self.fast.offer(plan) {
                    self.give_back(displaced);
                }
            }
            let adoptions = self.fast.stats().adoptions;
            let trips = self.fast.stats().safety_trips;
            let recoveries = self.fast.stats().recoveries;
            let new_sample = last_sample != Some(sample.seq);
            last_sample = Some(sample.seq);
            new_samples += u64::from(new_sample);
            extra.new_samples = new_samples;
            let (u, retired) = self.fast.tick_sampled(n, &sample.x, new_sample);
            extra.stale_samples += u64::from(self.fast.sample_is_stale());
            let u = self.actuator.apply(n, &u, self.fast.stopped(), &sample);
            if let Some(plan) = retired {
                self.give_back(plan);
            }
            let plan_age_ns = if self.fast.stats().adoptions > adoptions {
                wake.saturating_sub(self.fast.plan().published_ns).max(1)
            } else {
                0
            };
            let tripped = self.fast.stats().safety_trips > trips;
            if tripped && self.fast.stats().last_trip.is_some_and(|c| c.is_fatal()) {
                self.fatal.store(true, Ordering::Release);
            }
            let interval = grid.interval_of(n);
            let boundary = last_interval != Some(interval);
            if boundary {
                last_interval = Some(interval);
                self.reload_live(&grid);
                // The state now, carried from the last sample when it is older.
                let x = self.fast.estimate();
                if self.requests.push(self.fast.request(n, x)).is_err() {
                    extra.dropped_requests += 1;
                }
            }
            // The counters once an interval, and at once on a trip or its
            // recovery so that the reporter tells them without delay.
            let recovered = self.fast.stats().recoveries > recoveries;
            if (boundary || tripped || recovered)
                && self
                    .reports
                    .push(Report::Stats(*self.fast.stats(), extra))
                    .is_err()
            {
                self.dropped_reports.fetch_add(1, Ordering::Relaxed);
            }
            let record = TickRecord {
                tick: n,
                latency_ns: wake.saturating_sub(deadline),
                exec_ns: now_ns().saturating_sub(wake),
                plan_age_ns,
                x: sample.x,
                u,
                own: sample.own,
                own_len: sample.own_len,
                max_disturbance: sample.max_disturbance,
                reference: self.fast.reference_point(n),
            };
            if self.reports.push(Report::Tick(record)).is_err() {
                self.dropped_reports.fetch_add(1, Ordering::Relaxed);
            }
            self.heartbeat.store(n, Ordering::Relaxed);
            let p = &self.progress;
            p.new_samples.store(new_samples, Ordering::Relaxed);
            p.adoptions
                .store(self.fast.stats().adoptions, Ordering::Relaxed);
            p.stopped.store(self.fast.stopped(), Ordering::Relaxed);
            if let Some(hook) = self.hook {
                hook(n);
            }
            // Skip, never burst: resume at the first deadline still ahead.
            n += 1;
            let now = now_ns();
            if now > self.timing.fast_deadline(n) {
                let behind = (now - self.timing.fast_deadline(n)) / self.timing.period_ns + 1;
                extra.missed_periods += behind;
                n += behind;
            }
        }
        let _ = self.reports.push(Report::Stats(*self.fast.stats(), extra));
        self.fast
    }
}
