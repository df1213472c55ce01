//! The optimizer thread: for each request, predict, solve and sweep with the
//! deadline t_{k+1}, then publish the plan.
//!
//! It is the only thread that owns plan boxes at rest: a fixed pool made at
//! start-up, refilled by the boxes the fast loop hands back, so plans are
//! never allocated or freed while running.

use super::clock::{now_ns, sleep_ns};
use super::faults::Faults;
use super::handoff::SolveRecord;
use super::setup::Timing;
use crate::control::{Optimizer, Plan, Request};
use crate::model::Model;
use crate::ocp::{Cost, Discretization, Solver};
use crossbeam_channel::Sender;
use std::sync::atomic::{AtomicBool, Ordering};

/// How long to wait between polls for a request, ns.
const POLL_NS: u64 = 200_000;

/// Everything the optimizer thread owns.
pub struct OptimizerThread<M, D, C, S, const NX: usize, const NU: usize> {
    /// The optimizer component.
    pub optimizer: Optimizer<M, D, C, S, NX, NU>,
    /// Plan boxes at rest.
    pub pool: Vec<Box<Plan<NX, NU>>>,
    /// Requests from the fast loop.
    pub requests: rtrb::Consumer<Request<NX>>,
    /// Boxes handed back by the fast loop.
    pub retired: rtrb::Consumer<Box<Plan<NX, NU>>>,
    /// Published plans.
    pub plans: rtrb::Producer<Box<Plan<NX, NU>>>,
    /// Solve records for the reporter.
    pub records: Sender<SolveRecord>,
    /// The time base.
    pub timing: Timing,
    /// Injected faults.
    pub faults: Faults,
}

impl<M, D, C, S, const NX: usize, const NU: usize> OptimizerThread<M, D, C, S, NX, NU>
where
    M: Model<NX, NU>,
    D: Discretization<NX, NU>,
    C: Cost<NX, NU>,
    S: Solver<D, C, NX, NU>,
{
    /// Sleeps `seconds` of injected solver time in slices, so that a stop is
    /// still honoured within a millisecond.
    fn injected_delay(seconds: f64, stop: &AtomicBool) {
        let end = now_ns() + (seconds * 1e9) as u64;
        while !stop.load(Ordering::Relaxed) && now_ns() < end {
            sleep_ns((end.saturating_sub(now_ns())).min(1_000_000));
        }
    }

    /// Runs until `stop`.
    pub fn run(mut self, stop: &AtomicBool) {
        while !stop.load(Ordering::Relaxed) {
            while let Ok(plan) = self.retired.pop() {
                self.pool.push(plan);
            }
            // Only the newest request matters: older intervals have passed.
            let mut newest = None;
            while let Ok(req) = self.requests.pop() {
                newest = Some(req);
            }
            let Some(req) = newest else {
                sleep_ns(POLL_NS);
                continue;
            };
            let Some(mut plan) = self.pool.pop() else {
                // Every box is in flight; the fast loop will return one.
                sleep_ns(POLL_NS);
                continue;
            };
            let taken = now_ns();
            let t = req.tick as f64 * self.timing.dt;
            let start_tick = (req.k + 1) * self.optimizer.loop_config().ticks_per_interval;
            let deadline = self.timing.fast_deadline(start_tick);
            Self::injected_delay(self.faults.solver_delay(t, req.k), stop);
            let solved = !self.faults.solver_fails(t)
                && self
                    .optimizer
                    .plan(&req, &mut plan, &|| now_ns() >= deadline)
                    .is_ok();
            if solved && self.faults.corrupts_plan(t) {
                plan.solution.u[0][0] = f64::NAN;
            }
            let published = now_ns();
            let record = SolveRecord {
                solve_ns: published - taken,
                ok: solved,
                late: published > deadline,
            };
            let _ = self.records.try_send(record);
            if !solved {
                self.pool.push(plan);
                continue;
            }
            plan.published_ns = published;
            if let Err(rtrb::PushError::Full(plan)) = self.plans.push(plan) {
                self.pool.push(plan);
            }
        }
    }
}
