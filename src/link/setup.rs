//! What both ends of the link take from the config: the model's identity on
//! the wire, the key, which states are angles, and the unwrapping of those
//! angles when a robot sends them wrapped.

use super::key::KeySlot;
use super::mac::{KeyError, Mac};
use super::protocol::Wire;
use crate::config::{Config, ModelKind};
use nalgebra::SVector;
use std::f64::consts::{PI, TAU};

/// The config's `model.kind`, as the wire identifies it.
pub fn model_kind(cfg: &Config) -> &'static str {
    match &cfg.model {
        ModelKind::DoubleIntegrator => "double_integrator",
        ModelKind::Unicycle => "unicycle",
        ModelKind::Named(spec) => spec.info.kind(),
    }
}

/// Which states are angles (unit "rad"), one bit each from bit 0: the
/// unicycle's θ, the cart-pole's θ, a registered model's states in "rad".
pub fn angle_mask(cfg: &Config) -> u64 {
    match &cfg.model {
        ModelKind::DoubleIntegrator => 0,
        ModelKind::Unicycle => 1 << 2,
        ModelKind::Named(spec) => spec
            .info
            .states()
            .iter()
            .enumerate()
            .filter(|(_, v)| v.unit == "rad")
            .fold(0, |m, (i, _)| m | 1 << i),
    }
}

/// The link of `cfg` for a model of `nx` states and `nu` inputs, with the
/// key of `link.key_file` when it is set.
pub fn wire(cfg: &Config, nx: usize, nu: usize) -> Result<Wire, KeyError> {
    let mac = cfg
        .link
        .key_file
        .as_deref()
        .map(Mac::from_file)
        .transpose()?;
    Ok(Wire::new(model_kind(cfg), nx, nu, mac))
}

/// [`wire`], and the key file's slot for a reload to read it again.
pub fn wire_reloadable(
    cfg: &Config,
    nx: usize,
    nu: usize,
) -> Result<(Wire, Option<KeySlot>), KeyError> {
    let Some(path) = cfg.link.key_file.as_deref() else {
        return Ok((Wire::new(model_kind(cfg), nx, nu, None), None));
    };
    let (slot, mac) = KeySlot::open(path)?;
    Ok((Wire::new(model_kind(cfg), nx, nu, Some(mac)), Some(slot)))
}

/// The model's input bounds U as (lower, upper), NU numbers each, if the
/// config sets any: a robot refuses an input outside them.
pub fn input_bounds(cfg: &Config) -> Option<(Vec<f64>, Vec<f64>)> {
    let b = cfg.constraints.input.as_ref()?;
    Some((b.lo.clone(), b.hi.clone()))
}

/// The largest input magnitude a robot takes when the config sets no
/// bounds: past it an input is no actuator's (u = 1e308 drives a simulated
/// plant to non-finite states within a tick).
pub const MAX_INPUT: f64 = 1e6;

/// True when some `u[i]` is beyond [`MAX_INPUT`] in magnitude.
pub fn absurd(u: &[f64]) -> bool {
    u.iter().any(|u| u.abs() > MAX_INPUT)
}

/// True when every `u[i]` is inside `[lo[i], hi[i]]` (up to rounding).
pub fn inside(u: &[f64], (lo, hi): &(Vec<f64>, Vec<f64>)) -> bool {
    let slack = |b: f64| 1e-9 * (1.0 + b.abs());
    u.iter()
        .zip(lo.iter().zip(hi))
        .all(|(&u, (&l, &h))| u >= l - slack(l) && u <= h + slack(h))
}

/// Makes a robot's angles continuous: each is taken as the one of its
/// values 2πk apart nearest the angle before, so a robot that wraps θ to
/// (−π, π] is read as one that does not. A robot whose angle turns by more
/// than π between two states is read wrongly (it cannot be told apart).
#[derive(Clone, Copy, Debug)]
pub struct Unwrap<const NX: usize> {
    mask: u64,
    last: Option<SVector<f64, NX>>,
}

impl<const NX: usize> Unwrap<NX> {
    /// The angles of `mask` ([`angle_mask`]).
    pub fn new(mask: u64) -> Self {
        Self { mask, last: None }
    }

    /// Starts again from the next state (a new session).
    pub fn reset(&mut self) {
        self.last = None;
    }

    /// `x` with its angles unwrapped against the state before.
    pub fn apply(&mut self, mut x: SVector<f64, NX>) -> SVector<f64, NX> {
        if let Some(last) = &self.last {
            for i in (0..NX).filter(|i| self.mask >> i & 1 == 1) {
                let d = (x[i] - last[i] + PI).rem_euclid(TAU) - PI;
                x[i] = last[i] + d;
            }
        }
        self.last = Some(x);
        x
    }
}

#[cfg(test)]
mod tests {
    use super::Unwrap;
    use nalgebra::Vector2;
    use std::f64::consts::PI;

    #[test]
    fn a_wrapped_angle_is_read_continuous_and_a_continuous_one_unchanged() {
        let mut u = Unwrap::<2>::new(0b10);
        let mut got = Vec::new();
        for k in 0..40 {
            let turn = 0.2 * k as f64; // past π and on
            let wrapped = (turn + PI).rem_euclid(2.0 * PI) - PI;
            got.push(u.apply(Vector2::new(turn, wrapped)));
        }
        for (k, x) in got.iter().enumerate() {
            assert!((x[1] - 0.2 * k as f64).abs() < 1e-9, "{k}: {x}");
            assert_eq!(x[0], 0.2 * k as f64, "not an angle: untouched");
        }
        let mut c = Unwrap::<2>::new(0b10);
        for k in 0..40 {
            let x = Vector2::new(0.0, 5.0 - 0.3 * k as f64);
            assert_eq!(c.apply(x), x);
        }
    }
}
