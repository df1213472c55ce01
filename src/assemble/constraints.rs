//! The OCP's constraints from the config's, built the same way for every
//! model: the input bounds U, which must hold the set point's input, the
//! state bounds as written (which the fast loop and the record measure
//! against) and as planned (`control.state_margin` inside them), and the
//! path and terminal constraints a model declares, with their weights.

use super::{AssembleError, invalid};
use crate::config::Config;
use crate::control::Planner;
use crate::model::ModelSpec;
use crate::model::auto_constraints::AutoConstraints;
use crate::ocp::{InputBounds, MAX_CONSTRAINTS, PathConstraints, Problem, StateBounds};
use nalgebra::SVector;
use std::sync::Arc;

/// The constraints of one controller, in its model's own coordinates.
#[derive(Clone, Debug)]
pub struct Constraints<const NX: usize, const NU: usize> {
    /// U, when the inputs are bounded.
    pub input: Option<InputBounds<NU>>,
    /// The state bounds as written.
    pub written: Option<StateBounds<NX>>,
    /// The state bounds the plans keep to: the margin inside the written ones.
    pub planned: Option<StateBounds<NX>>,
    /// The path and terminal constraints the model declares.
    pub path: Option<PathConstraints<NX, NU>>,
}

impl<const NX: usize, const NU: usize> Constraints<NX, NU> {
    /// `cfg`'s constraints, sized NX and NU (validated: the config's lists
    /// have the model's lengths).
    pub fn of(cfg: &Config) -> Self {
        let c = &cfg.constraints;
        let input = c.input.as_ref().map(|b| InputBounds {
            lo: vector(&b.lo),
            hi: vector(&b.hi),
        });
        let (written, planned) = c
            .state
            .as_ref()
            .map(|sb| {
                let (lo, hi, margin, weight) = (
                    vector(&sb.lo),
                    vector(&sb.hi),
                    vector(&sb.margin),
                    vector(&sb.weight),
                );
                (
                    StateBounds::new(lo, hi, weight),
                    StateBounds::new(lo + margin, hi - margin, weight),
                )
            })
            .unzip();
        Self {
            input,
            written,
            planned,
            path: None,
        }
    }

    /// The same with the path and terminal constraints `m` declares, if
    /// any, weighted as `cfg` says.
    pub fn declared_by<M: ModelSpec<NX, NU, NY>, const NY: usize>(
        mut self,
        cfg: &Config,
        m: &M,
    ) -> Self {
        if M::CONSTRAINTS.is_empty() && M::TERMINAL_CONSTRAINTS.is_empty() {
            return self;
        }
        let weights = |w: &[f64]| {
            let mut out = [f64::INFINITY; MAX_CONSTRAINTS];
            out[..w.len()].copy_from_slice(w);
            out
        };
        let c = &cfg.constraints;
        self.path = Some(PathConstraints::new(
            Arc::new(AutoConstraints::<M, NX, NU, NY>::new(m.clone())),
            weights(&c.path_weight),
            weights(&c.terminal_weight),
        ));
        self
    }

    /// `cfg`'s constraints, refused unless U contains `u_ref`, the input
    /// that holds the set point's equilibrium at rest.
    pub fn holding(cfg: &Config, u_ref: &SVector<f64, NU>) -> Result<Self, AssembleError> {
        let c = Self::of(cfg);
        match (&c.input, &cfg.constraints.input) {
            (Some(u), Some(b)) if !u.contains(u_ref, 0.0) => Err(invalid(
                "control.input_min",
                format!("{:?}", b.lo),
                format!(
                    "U must contain the set point's equilibrium input {:?} (with control.input_max = {:?})",
                    u_ref.as_slice(),
                    b.hi
                ),
            )),
            _ => Ok(c),
        }
    }

    /// `problem` with these constraints, the state bounds in coordinates
    /// relative to `x_ref` (the solver's).
    pub fn on<D, C>(
        &self,
        problem: Problem<D, C, NX, NU>,
        x_ref: &SVector<f64, NX>,
    ) -> Problem<D, C, NX, NU>
    where
        D: crate::ocp::Discretization<NX, NU>,
        C: crate::ocp::Cost<NX, NU>,
    {
        let planned = self.planned.map(|mut b| {
            b.retarget(x_ref);
            b
        });
        let path = self.path.clone().map(|mut c| {
            c.retarget(x_ref);
            c
        });
        problem
            .with_bounds(self.input)
            .with_state_bounds(planned)
            .with_constraints(path)
    }
}

/// A static vector from a validated list of its length.
fn vector<const N: usize>(v: &[f64]) -> SVector<f64, N> {
    assert_eq!(v.len(), N, "validated against the model's dimensions");
    SVector::from_iterator(v.iter().copied())
}

/// Refuses a config one of whose waypoints no plan could come to rest at
/// (its state beyond a hard bound), naming the waypoints.
pub fn check_waypoints<const NX: usize, const NU: usize>(
    planner: &dyn Planner<NX, NU>,
    cfg: &Config,
) -> Result<(), AssembleError> {
    let Some(why) = planner.refuses(&cfg.reference) else {
        return Ok(());
    };
    if cfg.reference.trajectory().is_some() {
        return Err(invalid("reference.trajectory", "(a row)", why));
    }
    let points: Vec<[f64; 2]> = cfg
        .reference
        .waypoints()
        .iter()
        .map(|p| [p.x, p.y])
        .collect();
    let written = match points[..] {
        [] => "(none: the origin)".to_string(),
        _ => format!("{points:?}"),
    };
    Err(invalid("reference.waypoints", written, why))
}
