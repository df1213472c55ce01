//! The time grid and the set points.

use super::super::raw::{RawControl, RawOcp, RawReference};
use super::super::{ConfigError, limits};
use super::check::{echo, invalid, milliseconds_hint, per_name, ratio, seconds};
use crate::config::keys::{control, ocp, reference as keys};
use crate::control::{Grid, MAX_WAYPOINTS, Reference};
use nalgebra::Vector2;

/// T, Δ, h and the tick, each a whole multiple of the next.
pub(super) fn grid(o: &RawOcp, c: &RawControl) -> Result<Grid, ConfigError> {
    let horizon = ocp::HORIZON.check(o.horizon)?;
    let step = ocp::STEP.check(o.step)?;
    if step > horizon {
        return Err(invalid(
            "ocp.step",
            seconds(step),
            format!("must not exceed ocp.horizon = {}", seconds(horizon)),
        ));
    }
    let steps = ratio("ocp.horizon", horizon, step, "ocp.step")?;
    let steps = usize::try_from(steps).unwrap_or(usize::MAX);
    let memory = limits::plan_memory(steps);
    if memory > limits::MAX_PLAN_MEMORY {
        return Err(invalid(
            "ocp.horizon",
            seconds(horizon),
            format!(
                "{} grid steps of ocp.step = {} need about {} MiB of plan buffers (at most {} MiB)",
                echo(steps.to_string()),
                seconds(step),
                echo((memory >> 20).to_string()),
                limits::MAX_PLAN_MEMORY >> 20
            ),
        ));
    }
    let h = control::SAMPLING_PERIOD.check(c.sampling_period)?;
    if h > horizon {
        // A ratio of 10 or more suggests milliseconds (which make it 1000).
        let hint = if h >= 10.0 * horizon {
            milliseconds_hint(h, |s| s <= horizon)
        } else {
            String::new()
        };
        return Err(invalid(
            "control.sampling_period",
            seconds(h),
            format!("must not exceed ocp.horizon = {}{hint}", seconds(horizon)),
        ));
    }
    ratio("control.sampling_period", h, step, "ocp.step")?;
    let tick = control::TICK.check(c.tick)?;
    Ok(Grid {
        tick_period: tick,
        grid_step: step,
        sampling_period: h,
        horizon,
        ticks_per_step: ratio("ocp.step", step, tick, "control.tick")?,
        ticks_per_interval: ratio("control.sampling_period", h, tick, "control.tick")?,
        steps,
    })
}

/// `[reference]`: the waypoints and the time each is held. A lone waypoint
/// is held for good, so it needs no dwell. Each has one number per set-point
/// coordinate (`p_x, p_y`, or a named model's); a set point of one is
/// stored as (p, 0).
pub(super) fn reference(r: &RawReference, coordinates: &[&str]) -> Result<Reference, ConfigError> {
    // A trajectory is read after validation, from the file's directory.
    match (&r.trajectory, r.looped) {
        (Some(path), _) if r.waypoints.is_some() || r.dwell.is_some() => {
            return Err(invalid(
                "reference.trajectory",
                format!("{path:?}"),
                "not with reference.waypoints or reference.dwell: the trajectory is the whole reference",
            ));
        }
        (None, true) => {
            return Err(invalid(
                "reference.loop",
                "true",
                "needs reference.trajectory",
            ));
        }
        _ => {}
    }
    let raw = r.waypoints.clone().unwrap_or_default();
    let mut waypoints = Vec::with_capacity(raw.len());
    for (i, p) in raw.iter().enumerate() {
        let key = format!("reference.waypoints[{i}]");
        let v = per_name(&key, p, coordinates)?;
        waypoints.push(Vector2::new(v[0], v.get(1).copied().unwrap_or(0.0)));
    }
    let dwell = match (r.dwell, waypoints.len()) {
        (Some(d), 1..) => keys::DWELL.check(d)?,
        (None, 2..) => {
            return Err(invalid(
                "reference.dwell",
                "(missing)",
                "required with two or more reference.waypoints (the seconds each is held)",
            ));
        }
        (Some(d), 0) => {
            return Err(invalid(
                "reference.dwell",
                seconds(d),
                "needs reference.waypoints",
            ));
        }
        // No waypoint or one: the schedule never moves on, whatever its dwell.
        (None, _) => Reference::default().dwell(),
    };
    Reference::new(&waypoints, dwell).map_err(|e| {
        invalid(
            "reference.waypoints",
            format!("({} points)", e.0),
            format!("at most {MAX_WAYPOINTS}"),
        )
    })
}
