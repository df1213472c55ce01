//! The virtual-time loop: plant, fast loop and planner on a tick counter.

use super::tracking::{Tracking, TrackingReport};
use crate::assemble::Parts;
use crate::control::{FastLoop, LoopStats, OptimizerError, Plan};
use crate::plant::SampleClock;
use crate::trace::{RowSink, column_names};
use nalgebra::SVector;
use std::collections::VecDeque;

/// What a simulation produced, in the controller's dimensions.
pub struct Outcome<const NX: usize> {
    /// ∫ ℓ dt over the run (inputs held over each tick).
    pub cost: f64,
    /// The state after the last tick (after a fatal trip: the last state
    /// measured under control).
    pub final_state: SVector<f64, NX>,
    /// The fast loop's counters.
    pub stats: LoopStats,
    /// The largest disturbance norm the plant saw (Proposition 1's b).
    pub max_disturbance: f64,
    /// Solves or sweeps that failed: as in the daemon, no plan was published
    /// and the fast loop held its plan or fell back.
    pub optimizer_failures: u64,
    /// The regulated point's error at the end of each dwell, and over the run.
    pub tracking: TrackingReport,
    /// Why the last failed solve failed.
    pub last_failure: Option<OptimizerError>,
}

/// Runs `parts` for `duration_ticks` ticks, one row per tick into `rows`,
/// the fast loop getting a new sample at the ticks `clock` has one (the
/// last one held in between); each plan is delivered at its start tick
/// plus `plan_delay_ticks`.
pub fn simulate<const NX: usize, const NU: usize>(
    parts: Parts<NX, NU>,
    (duration_ticks, clock): (u64, SampleClock),
    plan_delay_ticks: u64,
    rows: &mut dyn RowSink,
) -> Outcome<NX> {
    let Parts {
        mut planner,
        loop_config,
        mut plant,
        cost: integrand,
    } = parts;
    let grid = loop_config.grid;
    let names = column_names(
        &planner.state_names(),
        &planner.input_names(),
        plant.own_names(),
    );
    rows.header(&names);
    let mut tracking = Tracking::new(&names);
    // A trajectory's set point moves every tick: it has no dwells to end.
    let dwells = loop_config.reference.trajectory().is_none();
    let predicts = planner.strategy().predicts();
    let first_due_tick = loop_config.first_due_tick;
    let mut fast = FastLoop::new(loop_config);
    let mut spare: Vec<Box<Plan<NX, NU>>> = Vec::new();
    let mut in_flight: VecDeque<(u64, Box<Plan<NX, NU>>)> = VecDeque::new();
    let mut cost = 0.0;
    let mut row = Vec::with_capacity(names.len());
    let mut optimizer_failures = 0;
    let mut last_failure = None;
    let mut final_state = plant.measure();
    let mut sample = final_state;

    // Solves the request of tick `n` and schedules its plan, or counts a failure.
    let mut solve = |planner: &mut Box<dyn crate::control::Planner<NX, NU> + Send>,
                     n: u64,
                     x,
                     fast: &FastLoop<NX, NU>,
                     spare: &mut Vec<_>,
                     in_flight: &mut VecDeque<_>| {
        let mut plan = spare.pop().unwrap_or_else(|| Box::new(Plan::new(&grid)));
        let req = fast.request(n, x);
        match planner.plan(&req, &mut plan, &|| false) {
            Ok(_) => in_flight.push_back((planner.plan_start(&req) + plan_delay_ticks, plan)),
            Err(e) => {
                spare.push(plan);
                optimizer_failures += 1;
                last_failure = Some(e);
            }
        }
    };
    for n in 0..duration_ticks {
        let t = grid.time(n);
        let x = plant.measure();
        let new_sample = clock.due(n.saturating_sub(1), n);
        if new_sample {
            sample = x;
        }
        let boundary = n % grid.ticks_per_interval == 0;
        // Without prediction the plan is for this very interval: solved
        // before the tick, taking no virtual time, from the state the fast
        // loop holds for it.
        if boundary && !predicts && n >= first_due_tick {
            let held = if new_sample { sample } else { fast.estimate() };
            solve(&mut planner, n, held, &fast, &mut spare, &mut in_flight);
        }
        while in_flight.front().is_some_and(|(due, _)| *due <= n) {
            let (_, plan) = in_flight.pop_front().expect("checked above");
            spare.extend(fast.offer(plan));
        }
        let (u, retired) = fast.tick_sampled(n, &sample, new_sample);
        spare.extend(retired);
        if fast.stats().last_trip.is_some_and(|c| c.is_fatal()) {
            // As the daemon does: stop, with the run scored and recorded up
            // to the last state that was under control.
            break;
        }
        final_state = x;
        if boundary && predicts {
            solve(
                &mut planner,
                n,
                fast.estimate(),
                &fast,
                &mut spare,
                &mut in_flight,
            );
        }
        let r = fast.reference_point(n);
        let p = planner.output_point(&x);
        tracking.error((p[0] - r[0]).hypot(p[2] - r[2]));
        cost += integrand(&x, &r, &u) * grid.tick_period;
        row.clear();
        row.push(t);
        row.extend_from_slice(x.as_slice());
        row.extend_from_slice(u.as_slice());
        plant.write_own_state(&mut row);
        plant.advance(t, grid.tick_period, &u);
        plant.write_own_input(&mut row);
        row.extend_from_slice(&[r[0], r[2]]);
        rows.push(&row);
        if dwells {
            tracking.observe(&row);
        }
    }
    if fast.stats().last_trip.is_none_or(|c| !c.is_fatal()) {
        final_state = plant.measure();
    }
    Outcome {
        cost,
        final_state,
        stats: *fast.stats(),
        max_disturbance: plant.max_disturbance(),
        optimizer_failures,
        tracking: tracking.finish(),
        last_failure,
    }
}
