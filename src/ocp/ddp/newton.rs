//! The Newton iteration of DDP: the full second-order backward pass with
//! box-QP steps, forward roll-outs of the resulting policy, and the line
//! search and regularization around them.

use super::DdpSolver;
use super::gaps::Expected;
use crate::model::SecondOrder;
use crate::ocp::box_qp;
use crate::ocp::{Cost, Discretization, InputBounds, Problem, Solution, SolveError};
use nalgebra::{SMatrix, SVector};

/// A Gauss-Newton solve takes the dynamics' curvature in after this many
/// short steps in a row (α < 1) with an expected decrease below `NEAR`
/// (relative to 1 + J). Measured on the kinematic unicycle with its inputs
/// on their bounds for long stretches: Gauss-Newton crept to its optimum at
/// α = 0.5 in 363 iterations, with the curvature it took 32; switched so,
/// 34. Taken in from the start instead, or whenever steps are short, the
/// cart-pole's cold solve grew from 77 iterations to 274 and more: far from
/// the optimum its exact Hessian is no better a model.
const STALLS: usize = 3;
/// See [`STALLS`].
const NEAR: f64 = 1e-3;

/// Line-search step sizes tried in turn.
const ALPHAS: [f64; 8] = [1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625, 0.0078125];

impl<const NX: usize, const NU: usize> DdpSolver<NX, NU> {
    /// The backward pass along `sol` with regularization `mu` (with the
    /// dynamics' curvature where it keeps Q_uu positive definite when
    /// `exact`, for a Gauss-Newton solver); returns the expected decrease of
    /// the cost of a full step of a roll-out and the terms of its model, or
    /// None when a Quu is not positive definite.
    fn backward<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
        sol: &Solution<NX, NU>,
        mu: f64,
        exact: bool,
    ) -> Option<(f64, Expected)>
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let n = sol.steps();
        let mut v_x = sol.terminal_grad(p);
        let mut v_xx = p.terminal_hess(&sol.x[n]);
        if let Some(psi) = sol.stage_penalty(p, n) {
            v_xx += psi.xx;
        }
        let mut expected = 0.0;
        let mut model = Expected::default();
        let gaps = !self.feasible;
        if gaps {
            self.v_x[n] = v_x;
            self.v_xx[n] = v_xx;
        }
        for i in (0..n).rev() {
            let (x, u) = (&sol.x[i], &sol.u[i]);
            // Across an open gap the value function is expanded at the state
            // the gap closes to.
            if gaps {
                v_x += v_xx * self.gaps[i + 1];
            }
            // Gauss-Newton leaves out the dynamics' curvature: the step is
            // then a descent direction however large the costates, and its
            // derivatives cost a first-order pass. `exact` puts it back
            // wherever Q_uu stays positive definite with it (see `newton`).
            let (a, b, curv) = match (self.settings.gauss_newton, exact) {
                (false, _) => p.dynamics.derivatives(x, u, &v_x),
                (true, false) => {
                    let (a, b) = p.dynamics.jacobians(x, u);
                    (a, b, SecondOrder::zeros())
                }
                (true, true) => {
                    let (a, b, curv) = p.dynamics.derivatives(x, u, &v_x);
                    let q_uu = p.stage_hess(i, x, u).uu + curv.uu + b.tr_mul(&(v_xx * b));
                    let definite = (q_uu + SMatrix::<f64, NU, NU>::identity() * mu)
                        .cholesky()
                        .is_some();
                    (a, b, if definite { curv } else { SecondOrder::zeros() })
                }
            };
            let (mut l_x, mut l_u, mut l2) = p.stage_derivatives(i, x, u);
            if let Some(psi) = sol.stage_penalty(p, i) {
                (l_x, l_u) = (l_x + psi.x, l_u + psi.u);
                l2.xx += psi.xx;
                l2.ux += psi.ux;
                l2.uu += psi.uu;
            }
            let q_x = l_x + a.tr_mul(&v_x);
            let q_u = l_u + b.tr_mul(&v_x);
            let (va, vb) = (v_xx * a, v_xx * b);
            let q_xx = l2.xx + curv.xx + a.tr_mul(&va);
            let q_uu = l2.uu + curv.uu + b.tr_mul(&vb);
            let q_ux = l2.ux + curv.ux + b.tr_mul(&va);
            let q_uu_reg = q_uu + SMatrix::<f64, NU, NU>::identity() * mu;
            let (lo, hi) = match bounds {
                Some(bd) => (bd.lo - u, bd.hi - u),
                None => (
                    SVector::repeat(f64::NEG_INFINITY),
                    SVector::repeat(f64::INFINITY),
                ),
            };
            let qp = box_qp::solve(&q_uu_reg, &q_u, &lo, &hi)?;
            let mut qux_free = q_ux;
            for j in 0..NU {
                if !qp.free[j] {
                    qux_free.row_mut(j).fill(0.0);
                }
            }
            let k_fb = -(box_qp::masked(&q_uu_reg, &qp.free)
                .cholesky()?
                .solve(&qux_free));
            let k = qp.d;
            v_x = q_x + k_fb.tr_mul(&(q_uu * k)) + k_fb.tr_mul(&q_u) + q_ux.tr_mul(&k);
            let v = q_xx + k_fb.tr_mul(&(q_uu * k_fb)) + k_fb.tr_mul(&q_ux) + q_ux.tr_mul(&k_fb);
            v_xx = (v + v.transpose()) * 0.5;
            let (ku, kqk) = (k.dot(&q_u), k.dot(&(q_uu * k)));
            expected += ku + 0.5 * kqk;
            model.linear -= ku;
            model.quadratic -= kqk;
            if gaps {
                self.v_x[i] = v_x;
                self.v_xx[i] = v_xx;
            }
            self.k_ff[i] = k;
            self.k_fb[i] = k_fb;
        }
        Some((-expected, model))
    }

    /// Rolls the policy u = clamp(ū + αk + K(x − x̄)) forward into the
    /// candidate, leaving (1 − α) of each open gap; returns its cost.
    fn forward<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
        sol: &Solution<NX, NU>,
        alpha: f64,
    ) -> f64
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let c = &mut self.candidate;
        c.x[0] = sol.x[0];
        if p.has_multipliers() {
            c.nu.copy_from(&sol.nu);
        }
        for i in 0..sol.steps() {
            let mut u = sol.u[i] + self.k_ff[i] * alpha + self.k_fb[i] * (c.x[i] - sol.x[i]);
            if let Some(bd) = bounds {
                u = bd.clamp(&u);
            }
            c.u[i] = u;
            c.x[i + 1] = p.dynamics.transition(&c.x[i], &u);
            if !self.feasible && alpha < 1.0 {
                c.x[i + 1] -= self.gaps[i + 1] * (1.0 - alpha);
            }
        }
        c.cost(p)
    }

    /// Newton iterations (backward pass, line search) from the trajectory in
    /// `out` until the expected decrease is below the tolerance, the
    /// iteration budget is spent or `stop`; returns the iterations taken.
    /// From a multiple-shooting iterate (see [`super::gaps`]) the gaps close
    /// on the way; one still open at the end is closed by rolling out the
    /// inputs, so the result is always a roll-out. When it stops on its KKT
    /// test, the residuals it measured (and the costates) are left for
    /// [`DdpSolver::finish`]. With state bounds, at fixed multipliers (see
    /// [`DdpSolver::iterate`]).
    pub(super) fn newton<D, C>(
        &mut self,
        p: &Problem<D, C, NX, NU>,
        bounds: Option<&InputBounds<NU>>,
        out: &mut Solution<NX, NU>,
        budget: usize,
        stop: &dyn Fn() -> bool,
    ) -> Result<usize, SolveError>
    where
        D: Discretization<NX, NU>,
        C: Cost<NX, NU>,
    {
        let mut cost = out.cost(p);
        let (mut mu, mut iterations) = (0.0, 0);
        let (mut exact, mut stalls) = (false, 0);
        self.checked = None;
        while iterations < budget && !stop() {
            iterations += 1;
            let Some((expected, model)) = self.backward(p, bounds, out, mu, exact) else {
                mu = (mu * 10.0).max(1e-6);
                if mu > 1e8 {
                    self.feasible = true;
                    return Err(SolveError::NotPositiveDefinite { step: 0 });
                }
                continue;
            };
            if self.feasible && expected <= self.settings.tolerance * (1.0 + cost.abs()) {
                // Small steps left: done if the KKT residuals are met, or if
                // what is left is round-off; otherwise go on refining.
                if !self.settings.refine {
                    out.fill_costates(p);
                    break;
                }
                let kkt = out.fill_costates_and_kkt(p, bounds);
                if kkt.subproblem() <= self.settings.kkt_tolerance
                    || expected <= 1e-15 * (1.0 + cost.abs())
                {
                    self.checked = Some((kkt, bounds.is_some()));
                    break;
                }
            }
            let accepted = ALPHAS.iter().find_map(|&alpha| {
                let c = self.forward(p, bounds, out, alpha);
                if self.feasible {
                    return (c < cost - 1e-4 * alpha * expected).then_some((c, alpha));
                }
                // With gaps open the cost may rise as they close: a step is
                // taken when it rises by less than twice the model's rise,
                // or falls by a share of the model's fall.
                let e = self.expected_with_gaps(model, out, alpha);
                let ok = if e > 0.0 {
                    cost - c > 1e-4 * e
                } else {
                    cost - c > 2.0 * e
                };
                (ok && c.is_finite()).then_some((c, alpha))
            });
            match accepted {
                Some((c, alpha)) if !self.feasible => {
                    std::mem::swap(out, &mut self.candidate);
                    cost = c;
                    mu = if mu > 1e-6 { mu / 10.0 } else { 0.0 };
                    self.shrink_gaps(alpha);
                }
                Some((c, alpha)) => {
                    // Short steps near the optimum: the Gauss-Newton model
                    // is what stops a full step, so the curvature goes in.
                    let near = expected <= NEAR * (1.0 + cost.abs());
                    stalls = if alpha < 1.0 && near { stalls + 1 } else { 0 };
                    exact |= self.settings.gauss_newton && stalls >= STALLS;
                    // Swap buffers rather than copy: O(1), and nothing is allocated.
                    std::mem::swap(out, &mut self.candidate);
                    let decrease = cost - c;
                    cost = c;
                    mu = if mu > 1e-6 { mu / 10.0 } else { 0.0 };
                    // A full Newton step that moved the cost by less than
                    // √tolerance: stop if the KKT residuals are met (a third
                    // of a backward pass), rather than spend another backward
                    // pass to see the expected decrease vanish.
                    if alpha == 1.0
                        && decrease <= self.settings.tolerance.sqrt() * (1.0 + cost.abs())
                    {
                        let kkt = out.fill_costates_and_kkt(p, bounds);
                        if kkt.subproblem() <= self.settings.kkt_tolerance {
                            self.checked = Some((kkt, bounds.is_some()));
                            break;
                        }
                    }
                }
                None if exact => {
                    // The curvature led nowhere: back to Gauss-Newton.
                    exact = false;
                    stalls = 0;
                }
                None => {
                    // No decrease along this step: more regularization; at its
                    // limit the iterate is as good as this method gets.
                    mu = (mu * 10.0).max(1e-6);
                    if mu > 1e8 {
                        break;
                    }
                }
            }
        }
        if !self.feasible {
            out.roll_out(p);
            self.feasible = true;
            self.checked = None;
        }
        Ok(iterations)
    }
}
