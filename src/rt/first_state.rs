//! An external robot's first state, tried before any input is sent to it:
//! the in-process plant's start is tried at load (`assemble::tried`), but a
//! robot's is first known when it speaks.

use super::RtError;
use crate::config::Config;
use crate::control::tryout::Tryout;

/// Ok when the config's reference can be followed from an external
/// robot's `first` state: the way from it to the first waypoint (or the
/// origin) tried as at load, before any input is sent; a state 2 km from
/// the set point would otherwise be driven out of the envelope within a
/// second of tick 0.
pub(super) fn tried<const NX: usize, const NU: usize>(
    cfg: &Config,
    tryout: &mut Tryout<NX, NU>,
    first: &nalgebra::SVector<f64, NX>,
) -> Result<(), RtError> {
    let Err(refused) = tryout.first_leg(&cfg.reference, first, &cfg.safety) else {
        return Ok(());
    };
    let state: Vec<String> = first.iter().map(|v| format!("{v:?}")).collect();
    let target = match cfg.reference.waypoints().first() {
        _ if cfg.reference.trajectory().is_some() => {
            "to the first row of reference.trajectory".to_string()
        }
        Some(p) => format!("to reference.waypoints[0] = [{:?}, {:?}]", p.x, p.y),
        None => "to the origin (no reference.waypoints)".to_string(),
    };
    Err(RtError::FirstState {
        state: format!("[{}]", state.join(", ")),
        target,
        why: refused.why,
    })
}
