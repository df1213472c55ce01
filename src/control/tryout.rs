//! A reference tried in full before it is accepted, off the timed threads.
//!
//! Each leg of its schedule is solved cold on a copy of the planner: the
//! first waypoint from where the robot is (or starts), each next one from
//! rest at the one before, the first again from rest at the last (the
//! schedule cycles). A leg passes when its solve's iterate, converged or
//! not, is one the fast loop could apply and when the closed loop it predicts stays inside the
//! envelope by its margin: that plan followed over its whole horizon, then
//! the terminal law, tick by tick on a twin of the robot (the plant's own
//! dynamics, its actuation through the feedback linearization and its
//! disturbance included: from an exact rest an unstable loop would not be
//! perturbed) until the robot has had time to settle. A plan's
//! horizon may be shorter than the way to the set point, so its own states
//! say nothing of what follows; the terminal law is what the fast loop
//! falls back to without newer plans, and each newer plan starts from a
//! state this closed loop reaches, at no greater cost.

use super::{LoopConfig, LoopState, Plan, Planner, Reference, Request, SafetyConfig, ladder, law};
use crate::ocp::InputBounds;
use crate::plant::Plant;
use nalgebra::{SVector, Vector2, Vector4};
use std::time::{Duration, Instant};

/// How long one leg's cold solve may take.
const LEG_BUDGET: Duration = Duration::from_secs(2);
/// The terminal law is followed this many plan horizons past the plan's end…
const SETTLE_HORIZONS: f64 = 4.0;
/// …and at least this long, s.
const SETTLE_MIN_S: f64 = 10.0;

/// Ok when `solved` produced `plan`, valid under `bounds`, whose planned
/// states stay inside `envelope` by its margin; else why not.
pub fn judge<const NX: usize, const NU: usize>(
    envelope: &SafetyConfig,
    solved: &Result<(), String>,
    plan: &Plan<NX, NU>,
    bounds: Option<&InputBounds<NU>>,
) -> Result<(), String> {
    if let Err(e) = solved {
        return Err(format!(
            "the trial solve from the robot's predicted state at the next boundary failed ({e})"
        ));
    }
    // An iterate short of a KKT point is what the solver returns when
    // the set point is too far for it (a 5 km step: residuals of 1e5
    // after its iterations); adopted, every later plan is one too.
    if !plan.report.converged {
        let kkt = plan.report.kkt.map_or(f64::NAN, |k| k.max());
        return Err(format!(
            "the trial solve from the robot's predicted state at the next boundary did not converge (KKT residual {kkt:.3e} after {} iterations)",
            plan.report.iterations
        ));
    }
    usable(envelope, plan, bounds)
}

/// Ok when `plan` is one the fast loop may apply under `bounds` and its
/// planned states stay inside `envelope` by its margin, converged or not.
fn usable<const NX: usize, const NU: usize>(
    envelope: &SafetyConfig,
    plan: &Plan<NX, NU>,
    bounds: Option<&InputBounds<NU>>,
) -> Result<(), String> {
    if !ladder::valid(plan, bounds) {
        return Err(
            "the trial plan is not usable (a non-finite number, or an input outside U)".into(),
        );
    }
    let peak = plan
        .solution
        .x
        .iter()
        .map(|x| envelope.envelope_norm(x.as_slice()))
        .fold(0.0, f64::max);
    if !envelope.holds_setpoint(peak) {
        return Err(format!(
            "the trial plan takes the robot's positions and speeds to a norm of {peak:.1}, {}",
            envelope.outside_margin()
        ));
    }
    Ok(())
}

/// Why a reference was refused: the waypoint of the leg that failed.
#[derive(Clone, Debug, PartialEq)]
pub struct Refused {
    /// The waypoint's index in the schedule; None for a reference with no
    /// waypoint, whose one leg is the regulation to the origin from the
    /// robot's state (that state, not a set point, is then at fault).
    pub waypoint: Option<usize>,
    /// Why, in one line.
    pub why: String,
}

/// A planner's copy and a twin of the robot, to try references on.
pub struct Tryout<const NX: usize, const NU: usize> {
    planner: Box<dyn Planner<NX, NU> + Send>,
    robot: Box<dyn Plant<NX, NU> + Send>,
    plan: Box<Plan<NX, NU>>,
}

impl<const NX: usize, const NU: usize> Tryout<NX, NU> {
    /// A tryout on copies of `planner` and `robot`, or None when either
    /// cannot be copied.
    pub fn new(planner: &dyn Planner<NX, NU>, robot: &dyn Plant<NX, NU>) -> Option<Self> {
        let planner = planner.fork()?;
        let robot = robot.twin(&robot.measure())?;
        let plan = Box::new(Plan::new(&planner.loop_config().grid));
        Some(Self {
            planner,
            robot,
            plan,
        })
    }

    /// Ok when every leg of `reference` passes under `envelope`, its first
    /// from the robot's state `from` (None: from rest at the last waypoint,
    /// as each other leg).
    pub fn reference(
        &mut self,
        reference: &Reference,
        from: Option<&SVector<f64, NX>>,
        envelope: &SafetyConfig,
    ) -> Result<(), Refused> {
        if reference.trajectory().is_some() {
            // A trajectory is tried as its first leg: from the robot's state
            // to its first row. The run's safety envelope watches the rest
            // (each row was checked inside it at load).
            return match from {
                Some(x) => self.first_leg(reference, x, envelope),
                None => Ok(()),
            };
        }
        let points = reference.waypoints();
        if points.is_empty() {
            // Regulation to the origin, the paper's: no set point was asked
            // for, but the way there from where the robot is can be as far
            // as any waypoint's (a start 2 km away left the envelope 1 s in).
            // From rest at the origin there is nothing to try.
            return match from {
                Some(x) => self
                    .leg(x, Vector2::zeros(), envelope)
                    .map_err(|why| Refused {
                        waypoint: None,
                        why,
                    }),
                None => Ok(()),
            };
        }
        let lift = self.planner.loop_config().lift.clone();
        let rest = |p: &Vector2<f64>| lift(&Vector4::new(p.x, 0.0, p.y, 0.0));
        let mut legs: Vec<(SVector<f64, NX>, usize)> = Vec::with_capacity(points.len() + 1);
        if let Some(x) = from {
            legs.push((*x, 0));
        }
        for i in 1..points.len() {
            legs.push((rest(&points[i - 1]), i));
        }
        if points.len() > 1 || from.is_none() {
            legs.push((rest(&points[points.len() - 1]), 0));
        }
        for (x0, i) in legs {
            self.leg(&x0, points[i], envelope).map_err(|why| Refused {
                waypoint: Some(i),
                why,
            })?;
        }
        Ok(())
    }

    /// Ok when the first leg of `reference` passes under `envelope` from
    /// the robot's state `from`: to its first waypoint, or with none to the
    /// origin. For a robot whose state is first known when it speaks (over
    /// the link or ROS 2): the other legs start from rest at waypoints,
    /// known at load, and were tried then.
    pub fn first_leg(
        &mut self,
        reference: &Reference,
        from: &SVector<f64, NX>,
        envelope: &SafetyConfig,
    ) -> Result<(), Refused> {
        let (to, waypoint) = match (reference.trajectory(), reference.first_point()) {
            (Some(_), Some(p)) => (p, None),
            (None, Some(p)) => (p, Some(0)),
            (_, None) => (Vector2::zeros(), None),
        };
        self.leg(from, to, envelope)
            .map_err(|why| Refused { waypoint, why })
    }

    fn leg(
        &mut self,
        x0: &SVector<f64, NX>,
        to: Vector2<f64>,
        envelope: &SafetyConfig,
    ) -> Result<(), String> {
        let p = &mut self.planner;
        p.forget();
        p.set_reference(Reference::hold(to));
        let req = Request {
            k: 0,
            tick: 0,
            x: *x0,
            state: LoopState::initial(),
            disturbance: SVector::zeros(),
        };
        let end = Instant::now() + LEG_BUDGET;
        p.plan(&req, &mut self.plan, &|| Instant::now() >= end)
            .map_err(|e| format!("the trial solve failed ({e})"))?;
        // Convergence is not asked of a leg: its cold solve from rest is
        // harder than the optimizer's warm one (a waypoint beside a hard
        // wall stopped at a KKT residual of 0.18), and the optimizer's own
        // trial asks it of the plan it adopts. What a leg must show is the
        // envelope kept along the closed loop its iterate predicts.
        usable(envelope, &self.plan, p.loop_config().bounds.as_ref())?;
        let robot = self
            .robot
            .twin(&self.plan.x_pred)
            .ok_or("the robot's model cannot be placed at the plan's start")?;
        closed_loop(p.loop_config(), &self.plan, robot, envelope)
    }
}

/// Whether `plan` followed, then the terminal law, keeps `robot` inside
/// `envelope` by its margin.
fn closed_loop<const NX: usize, const NU: usize>(
    lc: &LoopConfig<NX, NU>,
    plan: &Plan<NX, NU>,
    mut robot: Box<dyn Plant<NX, NU> + Send>,
    envelope: &SafetyConfig,
) -> Result<(), String> {
    let grid = &lc.grid;
    let mut state = LoopState::initial();
    let mut x = robot.measure();
    law::adopt(lc, &mut state, plan, plan.start_tick, &x);
    let horizon = grid.steps as f64 * grid.grid_step;
    let settle = (SETTLE_HORIZONS * horizon).max(SETTLE_MIN_S);
    let ticks = ((horizon + settle) / grid.tick_period).ceil() as u64;
    let (mut peak, mut at) = (envelope.envelope_norm(x.as_slice()), 0);
    for k in 0..ticks {
        let tick = plan.start_tick + k;
        let u = law::input(lc, &mut state, plan, tick, &x);
        robot.advance(grid.time(tick), grid.tick_period, &u);
        x = robot.measure();
        let norm = envelope.envelope_norm(x.as_slice());
        // A non-finite state is the peak, and the end: the robot is lost.
        if !norm.is_finite() || norm > peak {
            (peak, at) = (norm, k + 1);
        }
        if !norm.is_finite() {
            break;
        }
    }
    if envelope.holds_setpoint(peak) {
        return Ok(());
    }
    Err(format!(
        "the predicted closed loop (the trial plan, then the terminal law, on the robot's model) takes the robot's positions and speeds to a norm of {peak:.1} {:.3} s after the boundary, {}",
        at as f64 * grid.tick_period,
        envelope.outside_margin()
    ))
}

/// A [`Tryout`] whatever its dimensions: what the control socket holds.
pub trait TryReference: Send {
    /// [`Tryout::reference`], the robot's state as a slice (its length NX).
    fn try_reference(
        &mut self,
        reference: &Reference,
        from: Option<&[f64]>,
        envelope: &SafetyConfig,
    ) -> Result<(), Refused>;
}

impl<const NX: usize, const NU: usize> TryReference for Tryout<NX, NU> {
    fn try_reference(
        &mut self,
        reference: &Reference,
        from: Option<&[f64]>,
        envelope: &SafetyConfig,
    ) -> Result<(), Refused> {
        let x = from
            .filter(|x| x.len() == NX)
            .map(SVector::<f64, NX>::from_column_slice);
        self.reference(reference, x.as_ref(), envelope)
    }
}
