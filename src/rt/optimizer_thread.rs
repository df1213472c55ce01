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

use super::trial::Trial;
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
    /// Returns whether the reference changed, and the trial a new one must
    /// pass with the reference to go back to.
    fn apply_commands(&mut self, req: &Request<NX>) -> (bool, Option<(Reference, Trial)>) {
        let start = self.timing.grid.time(self.planner.plan_start(req));
        let mut changed = false;
        let mut pending: Option<(Reference, Trial)> = None;
        while let Ok(c) = self.commands.try_recv() {
            changed |= matches!(c, OptimizerCommand::Reference(_));
            match c {
                OptimizerCommand::Faults(spec) => self.faults = Faults::new(spec, 1),
                OptimizerCommand::Reference(ReferenceChange::Set(r, trial)) => {
                    let r = r.starting_at(start);
                    // A waypoint no plan could rest at is refused untried.
                    if let Some(why) = self.planner.refuses(&r) {
                        match trial {
                            Some(t) => {
                                let _ = t.tell(Err(why));
                            }
                            None => tracing::warn!(reason = why.as_str(), "a reference refused"),
                        }
                        continue;
                    }
                    match &mut self.paused {
                        // Nothing is solved for it until `resume`: no trial.
                        Some(saved) => {
                            *saved = r;
                            if let Some(t) = trial {
                                let _ = t.tell(Ok(()));
                            }
                        }
                        None => {
                            let old = match pending.take() {
                                Some((old, superseded)) => {
                                    let _ = superseded
                                        .tell(Err("superseded by a newer reference".into()));
                                    old
                                }
                                None => self.planner.reference(),
                            };
                            self.planner.set_reference(r);
                            pending = trial.map(|t| (old, t));
                        }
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
        (changed, pending)
    }

    /// One solve of `req` into `plan` that stops at `stop_at`, with the
    /// injected faults; Err says why there is no plan.
    fn solve(
        &mut self,
        req: &Request<NX>,
        plan: &mut Plan<NX, NU>,
        stop_at: u64,
        stop: &AtomicBool,
    ) -> Result<(), String> {
        let t = self.timing.grid.time(req.tick);
        Self::injected_delay(self.faults.solver_delay(t, req.k), stop);
        if self.faults.solver_fails(t) {
            return Err("an injected solver failure".into());
        }
        self.planner
            .plan(req, plan, &|| now_ns() >= stop_at)
            .map_err(|e| e.to_string())?;
        if self.faults.corrupts_plan(t) {
            plan.solution.u[0][0] = f64::NAN;
        }
        Ok(())
    }

    /// Whether `last`, solved and published, can be solved again for its
    /// boundary with a reference that came after it: only when a new plan
    /// will surely be in the fast loop before that boundary, where it
    /// displaces the first one, never after it (the fast loop would have
    /// adopted the first and run part of the interval on it, which the
    /// prediction of the next interval could not replay).
    fn time_for_again(&self, last: &Solved<NX>) -> bool {
        now_ns() + 3 * last.solve_ns + AGAIN_GUARD_NS < last.deadline
    }

    /// Runs until `stop`.
    pub fn run(mut self, stop: &AtomicBool) {
        let mut last: Option<Solved<NX>> = None;
        while !stop.load(Ordering::Relaxed) {
            while let Ok(plan) = self.retired.pop() {
                self.pool.push(plan);
            }
            // Only the newest request matters: older intervals have passed.
            let mut newest = None;
            while let Ok(req) = self.requests.pop() {
                newest = Some(req);
            }
            let again = newest.is_none();
            let req = match newest {
                Some(req) => req,
                None => {
                    match last.filter(|l| !self.commands.is_empty() && self.time_for_again(l)) {
                        Some(l) => l.req,
                        None => {
                            sleep_ns(POLL_NS);
                            continue;
                        }
                    }
                }
            };
            let Some(mut plan) = self.pool.pop() else {
                // Every box is in flight; the fast loop will return one.
                sleep_ns(POLL_NS);
                continue;
            };
            let taken = now_ns();
            let (changed, trial) = self.apply_commands(&req);
            let deadline = self.timing.fast_deadline(self.planner.plan_start(&req));
            if again && !changed {
                // Only faults came: they apply from the next request.
                self.pool.push(plan);
                last = None;
                continue;
            }
            let stop_at = if again {
                deadline - AGAIN_GUARD_NS / 2
            } else {
                deadline
            };
            let mut solved = self.solve(&req, &mut plan, stop_at, stop);
            // A second solve refused by its trial changes nothing: the plan
            // published before it stands, and its solve is not counted.
            let mut refused_again = false;
            if let Some((old, trial)) = trial {
                let bounds = self.planner.loop_config().bounds;
                let verdict = trial.judge(&solved, &plan, bounds.as_ref());
                if let Err(why) = trial.tell(verdict) {
                    tracing::debug!(reason = why.as_str(), "a commanded reference refused");
                    self.planner.set_reference(old);
                    if solved.is_ok() {
                        self.planner.retract();
                    }
                    refused_again = again;
                    solved = if again {
                        Err(why)
                    } else {
                        self.solve(&req, &mut plan, deadline, stop)
                    };
                }
            }
            let published = now_ns();
            if !refused_again {
                let _ = self.records.try_send(SolveRecord {
                    solve_ns: published - taken,
                    ok: solved.is_ok(),
                    late: published > deadline,
                });
            }
            let in_time = !again || published + AGAIN_GUARD_NS / 4 < deadline;
            if solved.is_ok() && !in_time {
                self.planner.retract();
            }
            if solved.is_err() || !in_time {
                self.pool.push(plan);
                continue;
            }
            plan.published_ns = published;
            if let Err(rtrb::PushError::Full(plan)) = self.plans.push(plan) {
                self.pool.push(plan);
                self.planner.retract();
                continue;
            }
            last = Some(Solved {
                req,
                deadline,
                solve_ns: published - taken,
            });
        }
    }
}

/// The request solved and published last, for a second solve when a new
/// reference comes before its boundary.
#[derive(Clone, Copy)]
struct Solved<const NX: usize> {
    req: Request<NX>,
    /// The fast loop's tick at the plan's start, ns.
    deadline: u64,
    /// How long its solve took, ns.
    solve_ns: u64,
}

/// What a second solve keeps from its boundary: it stops half this before
/// it and is published only a quarter of it before, ns.
const AGAIN_GUARD_NS: u64 = 20_000_000;
