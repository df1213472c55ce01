//! A [`ModelSpec`]'s constraints g(x, u) ≤ 0 and g_N(x) ≤ 0 with exact
//! Jacobians, by the same forward-mode automatic differentiation as its
//! vector field ([`super::auto`]): g evaluated in duals seeded on x, then on
//! u. On the stack throughout, so the solver may call it in every iteration.

use super::auto::seeded_jacobian;
use super::spec::{ModelSpec, Scalar};
use crate::ocp::{ConstraintFunctions, Linearized, MAX_CONSTRAINTS};
use nalgebra::SVector;
use std::marker::PhantomData;

/// The dimensions a [`ModelSpec`] is generic over.
type Dims<const NX: usize, const NU: usize, const NY: usize> = ([(); NX], [(); NU], [(); NY]);

/// The constraints `M` declares, as the solver evaluates them.
pub struct AutoConstraints<M, const NX: usize, const NU: usize, const NY: usize> {
    spec: M,
    _dims: PhantomData<fn() -> Dims<NX, NU, NY>>,
}

impl<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>
    AutoConstraints<M, NX, NU, NY>
{
    /// `spec`'s constraints.
    pub fn new(spec: M) -> Self {
        Self {
            spec,
            _dims: PhantomData,
        }
    }
}

/// `v` lifted into duals with no derivative part: a constant.
fn constant<S: Scalar, const N: usize>(v: &SVector<f64, N>) -> SVector<S, N> {
    v.map(S::from)
}

/// The first `count` of `write`'s values (the rest zero), as a vector a
/// Jacobian can be seeded through.
fn values<S: Scalar>(count: usize, write: impl FnOnce(&mut [S])) -> SVector<S, MAX_CONSTRAINTS> {
    let mut g = [S::from(0.0); MAX_CONSTRAINTS];
    write(&mut g[..count]);
    SVector::from(g)
}

impl<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>
    ConstraintFunctions<NX, NU> for AutoConstraints<M, NX, NU, NY>
{
    fn path(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> Linearized<NX, NU> {
        let m = M::CONSTRAINTS.len();
        let (g, g_x) = seeded_jacobian(
            |x| values(m, |g| self.spec.constraints(&x, &constant(u), g)),
            x,
        );
        let (_, g_u) = seeded_jacobian(
            |u| values(m, |g| self.spec.constraints(&constant(x), &u, g)),
            u,
        );
        let mut out = Linearized::zeros(m);
        for j in 0..m {
            out.value[j] = g[j];
            out.d_x[j] = g_x.row(j).transpose();
            out.d_u[j] = g_u.row(j).transpose();
        }
        out
    }

    fn terminal(&self, x: &SVector<f64, NX>) -> Linearized<NX, NU> {
        let m = M::TERMINAL_CONSTRAINTS.len();
        let (g, g_x) = seeded_jacobian(|x| values(m, |g| self.spec.terminal_constraints(&x, g)), x);
        let mut out = Linearized::zeros(m);
        for j in 0..m {
            out.value[j] = g[j];
            out.d_x[j] = g_x.row(j).transpose();
        }
        out
    }

    fn path_values(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> [f64; MAX_CONSTRAINTS] {
        values(M::CONSTRAINTS.len(), |g| self.spec.constraints(x, u, g)).into()
    }

    fn counts(&self) -> (usize, usize) {
        (M::CONSTRAINTS.len(), M::TERMINAL_CONSTRAINTS.len())
    }

    fn terminal_names(&self) -> Vec<&'static str> {
        M::TERMINAL_CONSTRAINTS.iter().map(|v| v.name).collect()
    }
}
