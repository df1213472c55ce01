//! The fast control-loop component: adopt, correct, apply.
//!
//! Everything it touches is preallocated: plans arrive as boxes that it swaps
//! with its own and hands back, so dropping (freeing) happens wherever the
//! caller chooses — in the daemon, off the fast thread.

use super::estimator::{EstimatorStats, Observer};
use super::ladder::{self, Boundaries, Verdict};
use super::law::{self, LoopConfig, LoopState, Mode};
use super::predict::Predictor;
use super::{Plan, Request, TripCause};
use nalgebra::SVector;

/// Counters of the fast loop, plain integers so that updating them is free.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoopStats {
    /// Ticks run.
    pub cycles: u64,
    /// Interval boundaries at which the due plan had not arrived.
    pub deadline_misses: u64,
    /// Interval boundaries passed in the safe state, or before the first
    /// plan requested after it: plans are held back then (for a stale or
    /// non-finite sample), so those are not the solver's misses.
    pub safe_state_misses: u64,
    /// Interval boundaries passed since the last adoption without a new plan.
    pub consecutive_misses: u32,
    /// The longest run of consecutive misses.
    pub max_consecutive_misses: u32,
    /// Plans adopted.
    pub adoptions: u64,
    /// Plans adopted after their start tick.
    pub late_adoptions: u64,
    /// Times the terminal law took over.
    pub fallbacks: u64,
    /// Plans rejected at adoption (a non-finite number, or u* outside U),
    /// plus ticks at which a held plan gave a non-finite input.
    pub rejected_plans: u64,
    /// The largest |δx₀| = |x_actual − x_predicted| seen at adoption.
    pub pred_error_max: f64,
    /// Times the safe state was entered (or a fatal cause added to it).
    pub safety_trips: u64,
    /// Of those, trips for want of fresh samples (with an external plant:
    /// link losses).
    pub stale_trips: u64,
    /// The cause of the latest trip.
    pub last_trip: Option<TripCause>,
    /// Ticks spent in the safe state.
    pub safe_ticks: u64,
    /// The tick the safe state in force was entered at; None outside it.
    /// A summary taken while a trip holds must not call it recovered.
    pub safe_since: Option<u64>,
    /// Times the safe state was left for the terminal law: the trips that
    /// recovered.
    pub recoveries: u64,
    /// Ticks the latest safe state left lasted (from its trip to its
    /// recovery), for the log's line on the recovery.
    pub recovered_after_ticks: u64,
    /// Plans discarded because they were requested from a sample taken
    /// before the samples became fresh again.
    pub stale_plans: u64,
    /// Plans adopted whose solve had not converged (stopped at the deadline,
    /// or short of the KKT tolerance).
    pub unconverged_plans: u64,
    /// The largest KKT residual of an adopted plan (0 when no solver reports one).
    pub max_kkt_residual: f64,
    /// The largest crossing of the state bounds by a sample, in the state's
    /// units (0 without state bounds).
    pub max_state_crossing: f64,
    /// Which state crossed its bound by [`LoopStats::max_state_crossing`],
    /// and at which tick.
    pub max_state_crossing_at: Option<(usize, u64)>,
    /// The largest value g > 0 of a declared path constraint at a sample
    /// and the input applied to it, in the constraint's unit (0 without
    /// constraints).
    pub max_constraint_crossing: f64,
    /// The disturbance observer's figures (zero without one).
    pub estimator: EstimatorStats,
}

/// The fast loop: holds the current plan and at most one pending plan.
pub struct FastLoop<const NX: usize, const NU: usize> {
    loop_config: LoopConfig<NX, NU>,
    state: LoopState<NX>,
    plan: Box<Plan<NX, NU>>,
    pending: Option<Box<Plan<NX, NU>>>,
    stats: LoopStats,
    /// The interval boundaries passed, for counting deadline misses.
    boundaries: Boundaries,
    /// The last finite input applied (held in the safe state).
    last_finite: SVector<f64, NU>,
    /// The tick the safe state was entered.
    safe_since: u64,
    /// Consecutive fresh, finite samples in the safe state.
    fresh_streak: u64,
    /// Plans requested before this tick are from before the recovery.
    fresh_since: u64,
    /// Ticks run since the last new sample.
    ticks_without_sample: u64,
    /// Set by a trip, cleared when a plan requested after it is adopted.
    awaiting_plan: bool,
    /// The state the law corrects on: the last sample, carried to the tick.
    predictor: Predictor<NX, NU>,
}

impl<const NX: usize, const NU: usize> FastLoop<NX, NU> {
    /// A fast loop with an empty plan buffer of the configured size.
    pub fn new(loop_config: LoopConfig<NX, NU>) -> Self {
        let mut plan = Box::new(Plan::new(&loop_config.grid));
        plan.reference = loop_config.reference;
        let observer = Observer::of(&loop_config.estimator);
        let predictor = Predictor::new(loop_config.model.clone(), observer);
        Self {
            predictor,
            plan,
            loop_config,
            state: LoopState::initial(),
            pending: None,
            stats: LoopStats::default(),
            boundaries: Boundaries::default(),
            last_finite: SVector::zeros(),
            safe_since: 0,
            fresh_streak: 0,
            fresh_since: 0,
            ticks_without_sample: 0,
            awaiting_plan: false,
        }
    }

    /// Offers a newly published plan; it is adopted at the first tick at or
    /// after its start. Returns the pending plan it displaces, if any.
    pub fn offer(&mut self, plan: Box<Plan<NX, NU>>) -> Option<Box<Plan<NX, NU>>> {
        self.pending.replace(plan)
    }

    /// One tick with a sample that is always fresh (the simulator's plant).
    pub fn tick(
        &mut self,
        tick: u64,
        x: &SVector<f64, NX>,
    ) -> (SVector<f64, NU>, Option<Box<Plan<NX, NU>>>) {
        self.tick_sampled(tick, x, true)
    }

    /// One tick with a sample that is new since the previous tick run, or
    /// not: check the sample (more than `max_sample_age` ticks run without a
    /// new one, or a non-finite one, trips the safe state), adopt a due plan, count
    /// a deadline miss at an interval boundary without its plan, and return
    /// the input, always finite and inside U, together with a plan buffer
    /// that is no longer needed. Without a new sample, the plan is adopted
    /// and corrected on the last one carried to this tick by the model
    /// ([`FastLoop::estimate`]); the checks judge the sample itself.
    pub fn tick_sampled(
        &mut self,
        tick: u64,
        sample: &SVector<f64, NX>,
        new_sample: bool,
    ) -> (SVector<f64, NU>, Option<Box<Plan<NX, NU>>>) {
        self.stats.cycles += 1;
        let before = self.state.mode;
        self.check_sample(tick, sample, new_sample);
        let dt = self.loop_config.grid.tick_period;
        // A robot held stopped does not apply the inputs: nothing to learn.
        let learn = !self.awaiting_plan;
        let estimate = self.predictor.at(tick, sample, (new_sample, learn), dt);
        if new_sample && learn {
            self.stats.estimator = self.predictor.observer_stats();
        }
        let x = &estimate;
        if let Some((j, crossing)) = self
            .loop_config
            .state_bounds
            .and_then(|sb| sb.worst(sample))
            && crossing > self.stats.max_state_crossing
        {
            self.stats.max_state_crossing = crossing;
            self.stats.max_state_crossing_at = Some((j, tick));
        }
        let mut retired = None;
        let mode = self.state.mode;
        if self
            .pending
            .as_ref()
            .is_some_and(|p| ladder::due(mode, p.start_tick, tick))
        {
            let mut plan = self.pending.take().expect("checked above");
            let bounds = self.loop_config.bounds.as_ref();
            match ladder::judge(&plan, tick, self.fresh_since, bounds) {
                Verdict::Stale => self.stats.stale_plans += 1,
                Verdict::Invalid => self.stats.rejected_plans += 1,
                Verdict::Adopt { late } => {
                    self.stats.adoptions += 1;
                    self.stats.unconverged_plans += u64::from(!plan.report.converged);
                    if let Some(kkt) = plan.report.kkt {
                        self.stats.max_kkt_residual = self.stats.max_kkt_residual.max(kkt.max());
                    }
                    self.stats.late_adoptions += u64::from(late);
                    std::mem::swap(&mut self.plan, &mut plan);
                    self.stats.consecutive_misses = 0;
                    self.awaiting_plan = false;
                    let err = law::adopt(&self.loop_config, &mut self.state, &self.plan, tick, x);
                    self.stats.pred_error_max = self.stats.pred_error_max.max(err);
                }
            }
            retired = Some(plan);
        }
        self.count_deadline(tick);
        let mut u = law::input(&self.loop_config, &mut self.state, &self.plan, tick, x);
        // A held plan that gives a non-finite input is a solver failure found
        // late: the terminal law takes over, and if it fails too, the safe state.
        if self.state.mode != Mode::Safe && !u.iter().all(|v| v.is_finite()) {
            self.stats.rejected_plans += 1;
            self.state.mode = Mode::Fallback;
            u = law::fallback(&self.loop_config, &self.plan, tick, x);
            if !u.iter().all(|v| v.is_finite()) {
                self.trip(tick, TripCause::NonFiniteInput);
            }
        }
        if self.state.mode == Mode::Safe {
            self.stats.safe_ticks += 1;
            u = if tick - self.safe_since < self.loop_config.safety.hold_ticks {
                self.last_finite
            } else {
                SVector::zeros()
            };
        } else {
            self.last_finite = u;
        }
        if self.state.mode == Mode::Fallback && before != Mode::Fallback {
            self.stats.fallbacks += 1;
        }
        if let Some(c) = &self.loop_config.constraints {
            let crossing = c.crossing(sample, &u);
            self.stats.max_constraint_crossing = self.stats.max_constraint_crossing.max(crossing);
        }
        self.predictor.applied(&u);
        (u, retired)
    }

    /// Trips the safe state on a non-finite or stale sample; in the safe
    /// state, counts fresh samples and leaves it (for the terminal law, then
    /// the first plan requested from a fresh sample) after enough of them.
    ///
    /// Staleness is counted in ticks the fast loop ran, not in wall time: a
    /// stall of the whole machine delays the plant and the fast loop alike,
    /// and the first tick after it may run before the plant has caught up;
    /// that is not a dead sensor.
    fn check_sample(&mut self, tick: u64, x: &SVector<f64, NX>, new_sample: bool) {
        let safety = self.loop_config.safety;
        let finite = x.iter().all(|v| v.is_finite());
        self.ticks_without_sample = if new_sample {
            0
        } else {
            self.ticks_without_sample + 1
        };
        let fresh = self.ticks_without_sample <= safety.max_sample_age;
        if !finite {
            self.trip(tick, TripCause::NonFiniteState);
        } else if safety.envelope_norm(x.as_slice()) > safety.max_state {
            self.trip(tick, TripCause::StateOutOfEnvelope);
        } else if !fresh {
            self.trip(tick, TripCause::StaleSample);
        }
        if self.state.mode != Mode::Safe {
            return;
        }
        self.fresh_streak = if finite && fresh {
            self.fresh_streak + 1
        } else {
            0
        };
        let recoverable = self.stats.last_trip.is_none_or(|c| !c.is_fatal());
        if recoverable && self.fresh_streak >= safety.recovery_ticks {
            self.state.mode = Mode::Fallback;
            self.fresh_since = tick + 1 - self.fresh_streak;
            self.stats.safe_since = None;
            self.stats.recoveries += 1;
            self.stats.recovered_after_ticks = tick - self.safe_since;
        }
    }

    /// Enters the safe state for `cause` (counted once per entry, and again
    /// when a fatal cause comes on top of a recoverable one).
    fn trip(&mut self, tick: u64, cause: TripCause) {
        let escalates = cause.is_fatal() && self.stats.last_trip.is_none_or(|c| !c.is_fatal());
        if self.state.mode != Mode::Safe || escalates {
            self.stats.safety_trips += 1;
            self.stats.stale_trips += u64::from(cause == TripCause::StaleSample);
            self.stats.last_trip = Some(cause);
        }
        self.awaiting_plan = true;
        if self.state.mode != Mode::Safe {
            self.state.mode = Mode::Safe;
            self.safe_since = tick;
            self.stats.safe_since = Some(tick);
        }
        self.fresh_streak = 0;
    }

    /// Counts the deadline misses at `tick` and hands over to the terminal
    /// law when the [`ladder`] says so.
    fn count_deadline(&mut self, tick: u64) {
        let c = &self.loop_config;
        let misses = self
            .boundaries
            .misses(&c.grid, c.first_due_tick, tick, &self.state);
        if misses == 0 {
            return;
        }
        if self.state.mode == Mode::Safe || self.awaiting_plan {
            self.stats.safe_state_misses += misses;
            return;
        }
        let s = &mut self.stats;
        s.deadline_misses += misses;
        s.consecutive_misses = s
            .consecutive_misses
            .saturating_add(u32::try_from(misses).unwrap_or(u32::MAX));
        s.max_consecutive_misses = s.max_consecutive_misses.max(s.consecutive_misses);
        if ladder::hands_over(
            c.max_consecutive_misses,
            s.consecutive_misses,
            self.state.mode,
        ) {
            self.state.mode = Mode::Fallback;
        }
    }

    /// The state at the latest tick the law corrected on: its sample when
    /// new, else the last sample carried to the tick with the model and
    /// the inputs applied since. What a request hands the optimizer.
    pub fn estimate(&self) -> SVector<f64, NX> {
        self.predictor.estimate()
    }

    /// E d̂: the disturbance estimate on the states' derivatives (zero
    /// without an observer); each request carries it to the optimizer.
    pub fn disturbance(&self) -> SVector<f64, NX> {
        self.predictor.disturbance()
    }

    /// The loop's current state (what the optimizer needs for its prediction).
    pub fn state(&self) -> LoopState<NX> {
        self.state
    }

    /// The request for a plan that tick `tick`, with the measured `x`, hands
    /// the optimizer: its interval, the measurement and the loop's state.
    pub fn request(&self, tick: u64, x: SVector<f64, NX>) -> Request<NX> {
        Request {
            k: self.loop_config.grid.interval_of(tick),
            tick,
            x,
            state: self.state,
            disturbance: self.predictor.disturbance(),
        }
    }

    /// True from a trip until a plan requested after the recovery is
    /// adopted: in the safe state, and under the terminal law that follows
    /// it. A plant that can be told to stop (an external robot) is kept
    /// stopped all that time, and moves again only on a plan solved from
    /// fresh samples.
    pub fn stopped(&self) -> bool {
        self.awaiting_plan
    }

    /// Whether the sample of the latest tick is stale: more ticks than
    /// [`super::SafetyConfig::stale_ticks`] (a few periods of the state
    /// rate) have run since it was new. A tick between two samples of a
    /// robot slower than the tick is not stale.
    pub fn sample_is_stale(&self) -> bool {
        self.ticks_without_sample > self.loop_config.safety.stale_ticks
    }

    /// The counters so far.
    pub fn stats(&self) -> &LoopStats {
        &self.stats
    }

    /// The set point (pₓ, 0, p_y, 0) of `tick` the loop regulates to: its
    /// plan's reference (before the first plan, the configured one).
    pub fn reference_point(&self, tick: u64) -> nalgebra::Vector4<f64> {
        self.plan.reference.at(self.loop_config.grid.time(tick))
    }

    /// The safe state's limits from the next tick on (a reload).
    pub fn set_safety(&mut self, safety: super::SafetyConfig) {
        self.loop_config.safety = safety;
    }

    /// The plan followed (or last followed, in fallback).
    pub fn plan(&self) -> &Plan<NX, NU> {
        &self.plan
    }

    /// The fixed parameters.
    pub fn loop_config(&self) -> &LoopConfig<NX, NU> {
        &self.loop_config
    }
}
