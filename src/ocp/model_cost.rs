//! The stage and terminal cost of a named model, on its output map:
//! ℓ = Δ(‖y(x) − y_ref‖²_Q + ‖u − u_ref‖²_R), φ = ‖y(x_N) − y_ref‖²_P (P on
//! the output) or ‖x_N − x_ref‖²_P (P on the state, from the linearization).
//!
//! The solver works relative to the set point's equilibrium (x_ref, u_ref):
//! its x is x − x_ref. The output map's derivatives are automatic; its
//! curvature, weighted by ∂ℓ/∂y, enters the Hessian as for the unicycle's
//! output point.

use super::Cost;
use crate::model::auto::{seeded_hessian, seeded_jacobian, weighted};
use crate::model::{ModelSpec, SecondOrder};
use nalgebra::{SMatrix, SVector};

/// Where the terminal weight P is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TerminalWeight<const NX: usize, const NY: usize> {
    /// On the output: φ = ‖y(x_N) − y_ref‖²_P.
    Output(SMatrix<f64, NY, NY>),
    /// On the state: φ = ‖x_N − x_ref‖²_P.
    State(SMatrix<f64, NX, NX>),
}

/// The output cost of a [`ModelSpec`].
#[derive(Clone, Debug)]
pub struct ModelCost<M, const NX: usize, const NU: usize, const NY: usize> {
    spec: M,
    q: SMatrix<f64, NY, NY>,
    r: SMatrix<f64, NU, NU>,
    terminal: TerminalWeight<NX, NY>,
    dt: f64,
    origin: SVector<f64, NX>,
    y_ref: SVector<f64, NY>,
    u_ref: SVector<f64, NU>,
}

impl<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize>
    ModelCost<M, NX, NU, NY>
{
    /// Q on y, R on u, the terminal weight, over grid steps of `dt`,
    /// relative to the equilibrium state `x_ref`.
    pub fn new(
        spec: M,
        q: SMatrix<f64, NY, NY>,
        r: SMatrix<f64, NU, NU>,
        terminal: TerminalWeight<NX, NY>,
        dt: f64,
        x_ref: &SVector<f64, NX>,
    ) -> Self {
        let mut cost = Self {
            spec,
            q,
            r,
            terminal,
            dt,
            origin: SVector::zeros(),
            y_ref: SVector::zeros(),
            u_ref: SVector::zeros(),
        };
        cost.retarget(x_ref);
        cost
    }

    /// ‖y(x̃ + x_ref) − y_ref‖²_W with its gradient and Hessian in x̃.
    fn on_output(
        &self,
        x: &SVector<f64, NX>,
        w: &SMatrix<f64, NY, NY>,
    ) -> (f64, SVector<f64, NX>, SMatrix<f64, NX, NX>) {
        let x = x + self.origin;
        let (y, j) = seeded_jacobian(|x| self.spec.output(&x), &x);
        let e = y - self.y_ref;
        let dy = 2.0 * (w * e);
        let curvature = seeded_hessian(|x| weighted(self.spec.output(&x), &dy), &x);
        (
            e.dot(&(w * e)),
            j.tr_mul(&dy),
            2.0 * j.tr_mul(&(w * j)) + curvature,
        )
    }

    fn terminal_all(&self, x: &SVector<f64, NX>) -> (f64, SVector<f64, NX>, SMatrix<f64, NX, NX>) {
        match &self.terminal {
            TerminalWeight::Output(p) => self.on_output(x, p),
            TerminalWeight::State(p) => (x.dot(&(p * x)), 2.0 * (p * x), 2.0 * p),
        }
    }
}

impl<M: ModelSpec<NX, NU, NY>, const NX: usize, const NU: usize, const NY: usize> Cost<NX, NU>
    for ModelCost<M, NX, NU, NY>
{
    fn stage(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> f64 {
        let x = x + self.origin;
        let e = self.spec.output(&x) - self.y_ref;
        let du = u - self.u_ref;
        self.dt * (e.dot(&(self.q * e)) + du.dot(&(self.r * du)))
    }
    fn stage_grad(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SVector<f64, NX>, SVector<f64, NU>) {
        let (gx, gu, _) = self.stage_derivatives(x, u);
        (gx, gu)
    }
    fn stage_hess(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> SecondOrder<NX, NU> {
        self.stage_derivatives(x, u).2
    }
    fn stage_derivatives(
        &self,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) -> (SVector<f64, NX>, SVector<f64, NU>, SecondOrder<NX, NU>) {
        let (_, gx, hxx) = self.on_output(x, &self.q);
        let hess = SecondOrder {
            xx: self.dt * hxx,
            ux: SMatrix::zeros(),
            uu: 2.0 * self.dt * self.r,
        };
        (
            self.dt * gx,
            2.0 * self.dt * (self.r * (u - self.u_ref)),
            hess,
        )
    }
    fn terminal(&self, x: &SVector<f64, NX>) -> f64 {
        match &self.terminal {
            TerminalWeight::Output(p) => {
                let e = self.spec.output(&(x + self.origin)) - self.y_ref;
                e.dot(&(p * e))
            }
            TerminalWeight::State(p) => x.dot(&(p * x)),
        }
    }
    fn terminal_grad(&self, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        self.terminal_all(x).1
    }
    fn terminal_hess(&self, x: &SVector<f64, NX>) -> SMatrix<f64, NX, NX> {
        self.terminal_all(x).2
    }
    fn retarget(&mut self, x_ref: &SVector<f64, NX>) {
        self.origin = *x_ref;
        self.y_ref = self.spec.output(x_ref);
        self.u_ref = self.spec.equilibrium_input(x_ref);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::KinematicUnicycle;

    /// The gradient and Hessian match central differences of the value, on
    /// a model whose output map is curved (the point ahead of a unicycle).
    #[test]
    fn derivatives_match_central_differences() {
        let m = KinematicUnicycle {
            la: 0.3,
            law_gain: 1.0,
        };
        let q = SMatrix::<f64, 2, 2>::new(2.0, 0.3, 0.3, 1.5);
        let r = SMatrix::<f64, 2, 2>::new(0.2, 0.0, 0.0, 0.4);
        let x_ref = SVector::from([1.0, -0.5, 0.0]);
        let cost = ModelCost::new(m, q, r, TerminalWeight::Output(q * 3.0), 0.05, &x_ref);
        let x = SVector::from([0.4, 0.2, 0.9]);
        let u = SVector::from([0.7, -0.3]);
        let (gx, gu, h) = cost.stage_derivatives(&x, &u);
        let e = 1e-6;
        for j in 0..3 {
            let mut d = SVector::<f64, 3>::zeros();
            d[j] = e;
            let fd = (cost.stage(&(x + d), &u) - cost.stage(&(x - d), &u)) / (2.0 * e);
            assert!((fd - gx[j]).abs() < 1e-7, "l_x[{j}]: {fd} vs {}", gx[j]);
            let (gp, _, _) = cost.stage_derivatives(&(x + d), &u);
            let (gm, _, _) = cost.stage_derivatives(&(x - d), &u);
            let col = (gp - gm) / (2.0 * e);
            assert!((col - h.xx.column(j)).amax() < 1e-6, "l_xx column {j}");
            let tp = cost.terminal_grad(&(x + d));
            let tm = cost.terminal_grad(&(x - d));
            let tcol = (tp - tm) / (2.0 * e);
            assert!((tcol - cost.terminal_hess(&x).column(j)).amax() < 1e-6);
            let tfd = (cost.terminal(&(x + d)) - cost.terminal(&(x - d))) / (2.0 * e);
            assert!((tfd - cost.terminal_grad(&x)[j]).abs() < 1e-6);
        }
        for j in 0..2 {
            let mut d = SVector::<f64, 2>::zeros();
            d[j] = e;
            let fd = (cost.stage(&x, &(u + d)) - cost.stage(&x, &(u - d))) / (2.0 * e);
            assert!((fd - gu[j]).abs() < 1e-7);
        }
        // At the equilibrium, with u = u_ref, the cost is zero.
        assert_eq!(cost.stage(&SVector::zeros(), &SVector::zeros()), 0.0);
    }
}
