//! The optimizer thread: for each request, predict, solve and sweep with the
//! deadline t_{k+1}, then publish the plan.
//!
//! It is the only thread that owns plan boxes at rest: a fixed pool made at
//! start-up, refilled by the boxes the fast loop hands back, so plans are
//! never allocated or freed while running.

use super::component::{Component, Ended, Ends};
use super::faults::Faults;
use super::handoff::{OptimizerCommand, ReferenceChange, SolveRecord};
use super::timing::Timing;
use crate::config::{RealtimeSpec, Role};
use crate::control::{Plan, Planner, Reference, Request};
use crate::os::clock::{now_ns, sleep_ns};
use crossbeam_channel::{Receiver, Sender};
use nalgebra::Vector2;
use std::sync::atomic::{AtomicBool, Ordering};

/// How long to wait between polls for a request, ns.
const POLL_NS: u64 = 200_000;

/// Everything the optimizer thread owns.
pub struct OptimizerThread<const NX: usize, const NU: usize> {
    /// The optimizer component.
    pub planner: Box<dyn Planner<NX, NU> + Send>,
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
    /// Changes from the control socket and reloads, applied before each solve.
    pub commands: Receiver<OptimizerCommand>,
    /// While paused: the reference to resume.
    pub paused: Option<Reference>,
}

impl<const NX: usize, const NU: usize> OptimizerThread<NX, NU> {
    /// The optimizer as a component: beside the reporter, at its priority.
    pub fn component(self, rt: &RealtimeSpec) -> Component<NX, NU> {
        Component {
            thread: "rhcd-optimizer",
            seat: rt.seat("optimizer", Role::Optimizer),
            vital: true,
            ends: Ends::OnHalt { join: 2 },
            body: Box::new(move |stop| {
                self.run(stop);
                Ended::Nothing
            }),
        }
    }

    /// Sleeps `seconds` of injected solver time in slices, so that a stop is
    /// still honoured within a millisecond.
    fn injected_delay(seconds: f64, stop: &AtomicBool) {
        let end = now_ns() + (seconds * 1e9) as u64;
        while !stop.load(Ordering::Relaxed) && now_ns() < end {
            sleep_ns((end.saturating_sub(now_ns())).min(1_000_000));
        }
    }

    /// Applies the queued changes to the plan `req` asks for: a new
    /// reference starts at that plan's start (the next boundary planned).
    fn apply_commands(&mut self, req: &Request<NX>) {
        let start = self.timing.grid.time(self.planner.plan_start(req));
        while let Ok(c) = self.commands.try_recv() {
            match c {
                OptimizerCommand::Faults(spec) => self.faults = Faults::new(spec, 1),
                OptimizerCommand::Reference(ReferenceChange::Set(r)) => {
                    let r = r.starting_at(start);
                    match &mut self.paused {
                        Some(saved) => *saved = r,
                        None => self.planner.set_reference(r),
                    }
                }
                OptimizerCommand::Reference(ReferenceChange::Pause) => {
                    if self.paused.is_none() {
                        self.paused = Some(self.planner.reference());
                        let x = if self.planner.strategy().predicts() {
                            self.planner.predict(req)
                        } else {
                            req.x
                        };
                        let p = self.planner.output_point(&x);
                        let hold = Reference::hold(Vector2::new(p[0], p[2]));
                        self.planner.set_reference(hold.starting_at(start));
                    }
                }
                OptimizerCommand::Reference(ReferenceChange::Resume) => {
                    if let Some(r) = self.paused.take() {
                        self.planner.set_reference(r);
                    }
                }
            }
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
            self.apply_commands(&req);
            let t = self.timing.grid.time(req.tick);
            let deadline = self.timing.fast_deadline(self.planner.plan_start(&req));
            Self::injected_delay(self.faults.solver_delay(t, req.k), stop);
            let solved = !self.faults.solver_fails(t)
                && self
                    .planner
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
