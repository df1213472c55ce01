//! The deadline ladder: what the fast loop applies when plans are late,
//! missing or bad (docs/design.md, "The deadline ladder"), decided here and
//! nowhere else.
//!
//! 1. An interval boundary passes without the plan for that interval: a
//!    deadline miss ([`Boundaries::misses`]). The held plan goes on,
//!    corrected at its current offset ([`Rung::Hold`]).
//! 2. A late plan is adopted mid-interval ([`Verdict::Adopt`]) and followed
//!    from its current offset ([`Rung::Follow`]).
//! 3. The held plan's horizon runs out ([`rung`]), or
//!    `control.max_consecutive_misses` boundaries pass without a new plan
//!    ([`hands_over`]): the terminal law takes over ([`Rung::Terminal`]) until
//!    the next valid plan.
//! 4. A plan with a non-finite number, or u* outside U, is a solver failure
//!    ([`valid`]): it is rejected at adoption and never reaches the plant.
//! 5. Before any plan, u = 0 ([`Rung::Zero`]); without a miss limit only for
//!    the first interval ([`hands_over`]), never a silent u = 0 after it.
//!
//! The fast loop and the optimizer's replay of its law both decide with
//! these functions, so what is predicted follows the same ladder as what is
//! applied. They run on the fast thread: plain arithmetic on values the
//! caller holds, no allocation, no lock, no logging.

use super::{Grid, LoopState, Mode, Plan};
use crate::ocp::InputBounds;

/// The rung that applies at a tick: where the input comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rung {
    /// Follow the plan at grid step `step`, `frac` of the way through it:
    /// within the first interval from its start (on time, or adopted late).
    Follow {
        /// Grid step of the tick into the plan.
        step: usize,
        /// Fraction of that step passed.
        frac: f64,
    },
    /// Hold the plan past its first interval (its successor missed its
    /// deadline), corrected at its current offset just as when following it.
    Hold {
        /// Grid step of the tick into the plan.
        step: usize,
        /// Fraction of that step passed.
        frac: f64,
    },
    /// The terminal law u = κ(x, r(t)).
    Terminal,
    /// u = 0: before any plan (and, in the law, the safe state, whose input
    /// the fast loop chooses itself).
    Zero,
}

/// The rung of `state` at `tick`. When the plan's horizon has run out at
/// `tick`, `state` hands over to the terminal law (`Mode::Fallback`).
#[inline]
pub fn rung<const NX: usize>(grid: &Grid, state: &mut LoopState<NX>, tick: u64) -> Rung {
    match state.mode {
        Mode::Plan => {
            let (step, frac) = grid.locate(state.plan_start, tick);
            if step >= grid.steps {
                state.mode = Mode::Fallback;
                Rung::Terminal
            } else if tick - state.plan_start < grid.ticks_per_interval {
                Rung::Follow { step, frac }
            } else {
                Rung::Hold { step, frac }
            }
        }
        Mode::Fallback => Rung::Terminal,
        Mode::Zero | Mode::Safe => Rung::Zero,
    }
}

/// What becomes of a pending plan at a tick at or after its start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Adopted; `late` when after its start tick (rung 2).
    Adopt {
        /// Adopted after its start tick.
        late: bool,
    },
    /// Discarded: requested from a sample taken before the samples became
    /// fresh again after a safety trip.
    Stale,
    /// Rejected: a solver failure (rung 4).
    Invalid,
}

/// True when the pending plan starting at `start_tick` is to be judged at
/// `tick`: it has started, and the loop is not in the safe state (which
/// adopts nothing).
#[inline]
pub fn due(mode: Mode, start_tick: u64, tick: u64) -> bool {
    mode != Mode::Safe && start_tick <= tick
}

/// The verdict on a due `plan` at `tick`; plans requested before
/// `fresh_since` are from before the samples recovered.
#[inline]
pub fn judge<const NX: usize, const NU: usize>(
    plan: &Plan<NX, NU>,
    tick: u64,
    fresh_since: u64,
    bounds: Option<&InputBounds<NU>>,
) -> Verdict {
    if plan.requested_tick < fresh_since {
        Verdict::Stale
    } else if valid(plan, bounds) {
        Verdict::Adopt {
            late: tick > plan.start_tick,
        }
    } else {
        Verdict::Invalid
    }
}

/// True when the prediction, the target, x*, u* and the gains K are finite
/// and every u* is in U: a plan that fails this is a solver failure and never
/// reaches the plant. The Aᵢ, Bᵢ that propagate δx and the slopes that
/// interpolate x* are not checked here, on the fast thread at adoption (they
/// would triple its 0.3 µs for the paper's plan): the fast loop reads them
/// step by step, and a non-finite input they give is a plan rejected there.
pub fn valid<const NX: usize, const NU: usize>(
    plan: &Plan<NX, NU>,
    bounds: Option<&InputBounds<NU>>,
) -> bool {
    plan.x_pred
        .iter()
        .chain(plan.target.iter())
        .all(|v| v.is_finite())
        && plan.solution.is_finite()
        && plan.gains.is_finite()
        && bounds.is_none_or(|b| plan.solution.u.iter().all(|u| b.contains(u, 1e-9)))
}

/// The interval boundaries the fast loop has passed, for counting deadline
/// misses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Boundaries {
    last_interval: Option<u64>,
}

impl Boundaries {
    /// The deadline misses at `tick` (0 except at the first tick run in an
    /// interval), after `state` has adopted whatever plan was due.
    ///
    /// From the interval of `first_due_tick` on, the plan for an interval
    /// must be the one followed at its first tick run: a driver that skips
    /// overrun ticks may land past the boundary itself. Boundaries the driver
    /// skipped altogether (it woke late, or the process was stopped) passed
    /// without their plan too: each is a miss.
    #[inline]
    pub fn misses<const NX: usize>(
        &mut self,
        grid: &Grid,
        first_due_tick: u64,
        tick: u64,
        state: &LoopState<NX>,
    ) -> u64 {
        let interval = grid.interval_of(tick);
        if self.last_interval == Some(interval) {
            return 0;
        }
        let first_unseen = self.last_interval.map_or(interval, |l| l + 1);
        self.last_interval = Some(interval);
        let due_from = first_unseen.max(grid.interval_of(first_due_tick));
        if due_from > interval {
            return 0;
        }
        let on_time = state.mode == Mode::Plan && state.plan_start == grid.interval_start(interval);
        interval - due_from + u64::from(!on_time)
    }
}

/// True when, after a deadline miss that made `consecutive_misses` in a row,
/// the terminal law takes over from `mode`: at `limit` misses in a row, or
/// without a limit (0) right away from u = 0 (which has only the first
/// interval) while a held plan waits for its horizon to run out.
#[inline]
pub fn hands_over(limit: u32, consecutive_misses: u32, mode: Mode) -> bool {
    let run_out = if limit > 0 {
        consecutive_misses >= limit
    } else {
        mode == Mode::Zero
    };
    run_out && matches!(mode, Mode::Plan | Mode::Zero)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    /// 10 ticks per grid step, 50 per interval, 20 steps (four intervals).
    fn grid() -> Grid {
        Grid {
            tick_period: 0.001,
            grid_step: 0.01,
            sampling_period: 0.05,
            horizon: 0.2,
            ticks_per_step: 10,
            ticks_per_interval: 50,
            steps: 20,
        }
    }

    fn following(plan_start: u64) -> LoopState<2> {
        LoopState {
            mode: Mode::Plan,
            plan_start,
            ..LoopState::initial()
        }
    }

    fn in_mode(mode: Mode) -> LoopState<2> {
        LoopState {
            mode,
            ..LoopState::initial()
        }
    }

    #[test]
    fn a_plan_is_followed_through_its_interval_at_its_offset() {
        let mut state = following(100);
        assert_eq!(
            rung(&grid(), &mut state, 100),
            Rung::Follow { step: 0, frac: 0.0 }
        );
        // Adopted late, mid-interval: followed from where it stands.
        assert_eq!(
            rung(&grid(), &mut state, 123),
            Rung::Follow { step: 2, frac: 0.3 }
        );
        assert_eq!(
            rung(&grid(), &mut state, 149),
            Rung::Follow { step: 4, frac: 0.9 }
        );
        assert_eq!(state.mode, Mode::Plan);
    }

    #[test]
    fn a_plan_past_its_interval_is_held_at_its_offset() {
        let mut state = following(100);
        assert_eq!(
            rung(&grid(), &mut state, 150),
            Rung::Hold { step: 5, frac: 0.0 }
        );
        assert_eq!(
            rung(&grid(), &mut state, 299),
            Rung::Hold {
                step: 19,
                frac: 0.9
            }
        );
        assert_eq!(state.mode, Mode::Plan);
    }

    #[test]
    fn the_terminal_law_takes_over_when_the_horizon_runs_out() {
        let mut state = following(100);
        assert_eq!(rung(&grid(), &mut state, 300), Rung::Terminal);
        assert_eq!(state.mode, Mode::Fallback, "and stays until the next plan");
        assert_eq!(rung(&grid(), &mut state, 301), Rung::Terminal);
    }

    #[test]
    fn zero_before_any_plan_and_in_the_safe_state() {
        let mut state = LoopState::<2>::initial();
        assert_eq!(rung(&grid(), &mut state, 0), Rung::Zero);
        let mut state = in_mode(Mode::Safe);
        assert_eq!(rung(&grid(), &mut state, 500), Rung::Zero);
        assert_eq!(state.mode, Mode::Safe);
    }

    #[test]
    fn a_boundary_is_a_miss_unless_its_plan_is_followed() {
        let g = grid();
        let mut b = Boundaries::default();
        // Before the first due boundary nothing is missed.
        assert_eq!(b.misses(&g, 50, 0, &in_mode(Mode::Zero)), 0);
        assert_eq!(b.misses(&g, 50, 50, &following(50)), 0, "on time");
        assert_eq!(b.misses(&g, 50, 51, &following(50)), 0, "same interval");
        assert_eq!(b.misses(&g, 50, 100, &following(50)), 1, "plan 2 missing");
        assert_eq!(b.misses(&g, 50, 120, &following(50)), 0, "counted once");
        // A late plan adopted mid-interval does not undo the miss; the next
        // boundary with its plan is on time again.
        assert_eq!(b.misses(&g, 50, 150, &following(150)), 0);
        assert_eq!(b.misses(&g, 50, 200, &in_mode(Mode::Fallback)), 1);
    }

    #[test]
    fn skipped_boundaries_are_each_a_miss() {
        let g = grid();
        let mut b = Boundaries::default();
        assert_eq!(b.misses(&g, 50, 50, &following(50)), 0);
        // Woke at tick 260: boundaries 100, 150, 200 passed unseen, and 250
        // (seen late) has its plan.
        assert_eq!(b.misses(&g, 50, 260, &following(250)), 3);
        // Then 300, 350 unseen and 400 without its plan.
        assert_eq!(b.misses(&g, 50, 420, &following(250)), 3);
    }

    #[test]
    fn the_first_tick_run_answers_only_for_its_own_boundary() {
        let g = grid();
        let mut b = Boundaries::default();
        // The first tick run is 130: the loop was not running at 50.
        assert_eq!(b.misses(&g, 50, 130, &in_mode(Mode::Zero)), 1);
        assert_eq!(b.misses(&g, 50, 150, &following(150)), 0);
    }

    #[test]
    fn the_miss_limit_hands_over_to_the_terminal_law() {
        assert!(!hands_over(3, 2, Mode::Plan));
        assert!(hands_over(3, 3, Mode::Plan));
        assert!(hands_over(3, 4, Mode::Zero));
        assert!(!hands_over(3, 2, Mode::Zero), "u = 0 lasts until the limit");
        // Nothing to hand over from the terminal law or the safe state.
        assert!(!hands_over(3, 5, Mode::Fallback));
        assert!(!hands_over(3, 5, Mode::Safe));
    }

    #[test]
    fn without_a_limit_zero_lasts_one_interval_and_a_held_plan_its_horizon() {
        assert!(hands_over(0, 1, Mode::Zero));
        assert!(!hands_over(0, 1_000, Mode::Plan));
        assert!(!hands_over(0, 1, Mode::Safe));
    }

    #[test]
    fn only_finite_plans_inside_u_are_valid() {
        let bounds = InputBounds {
            lo: SVector::<f64, 1>::from([-1.0]),
            hi: SVector::<f64, 1>::from([1.0]),
        };
        let mut plan = Plan::<2, 1>::new(&grid());
        assert!(valid(&plan, Some(&bounds)));
        plan.solution.u[3][0] = 1.0 + 1e-10;
        assert!(valid(&plan, Some(&bounds)), "on the bound, up to rounding");
        plan.solution.u[3][0] = 1.5;
        assert!(!valid(&plan, Some(&bounds)), "u* outside U");
        assert!(valid(&plan, None), "no U to be outside of");
        let mut plan = Plan::<2, 1>::new(&grid());
        plan.gains.k[7][(0, 1)] = f64::NAN;
        assert!(!valid(&plan, None), "a non-finite gain");
        let mut plan = Plan::<2, 1>::new(&grid());
        plan.x_pred[0] = f64::INFINITY;
        assert!(!valid(&plan, None), "a non-finite prediction");
        let mut plan = Plan::<2, 1>::new(&grid());
        plan.solution.x[20][1] = f64::NAN;
        assert!(!valid(&plan, None), "a non-finite state");
    }

    #[test]
    fn a_due_plan_is_stale_invalid_or_adopted_on_time_or_late() {
        let mut plan = Plan::<2, 1>::new(&grid());
        plan.start_tick = 100;
        plan.requested_tick = 60;
        assert!(!due(Mode::Plan, 100, 99));
        assert!(due(Mode::Fallback, 100, 100));
        assert!(!due(Mode::Safe, 100, 140), "the safe state adopts nothing");
        assert_eq!(judge(&plan, 100, 0, None), Verdict::Adopt { late: false });
        assert_eq!(judge(&plan, 130, 0, None), Verdict::Adopt { late: true });
        assert_eq!(judge(&plan, 100, 61, None), Verdict::Stale);
        plan.solution.u[0][0] = f64::NAN;
        assert_eq!(judge(&plan, 100, 0, None), Verdict::Invalid);
        assert_eq!(judge(&plan, 100, 61, None), Verdict::Stale, "stale first");
    }
}
