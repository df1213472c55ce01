//! General inequality constraints g(xᵢ, uᵢ) ≤ 0 on every stage i = 0 … N−1
//! (path; at i = 0 only those u₀ moves, x₀ being given) and g_N(x_N) ≤ 0 on
//! the last state (terminal), hard or soft, by
//! the same augmented Lagrangian as the state bounds
//! ([`super::StateBounds`]: its penalty ψ of each constraint's value c, with
//! slope clamp(ν + ρc, 0, w)).
//!
//! The constraint is nonlinear, so ψ(g(x, u)) is expanded by the chain rule:
//! ∇ψ = ψ′·∇g, and for the Hessian the Gauss-Newton term ψ″·∇g∇gᵀ (ρ where
//! the constraint is near or past activity). The term ψ′·∇²g is left out:
//! it is the constraint's curvature weighted by its multiplier, which the
//! outer loop moves; leaving it out keeps each subproblem's Hessian
//! positive semi-definite in the penalty, at the price of a slower final
//! approach where a strongly curved constraint is active.

use super::state_bounds::one;
use nalgebra::{SMatrix, SVector};
use std::sync::Arc;

/// The most constraints of either kind a model may declare.
pub const MAX_CONSTRAINTS: usize = 8;

/// Constraint values and their Jacobians at one stage (the first `count`
/// entries are used).
#[derive(Clone, Copy, Debug)]
pub struct Linearized<const NX: usize, const NU: usize> {
    /// How many constraints.
    pub count: usize,
    /// gⱼ.
    pub value: [f64; MAX_CONSTRAINTS],
    /// ∂gⱼ/∂x.
    pub d_x: [SVector<f64, NX>; MAX_CONSTRAINTS],
    /// ∂gⱼ/∂u (zero for a terminal constraint).
    pub d_u: [SVector<f64, NU>; MAX_CONSTRAINTS],
}

impl<const NX: usize, const NU: usize> Linearized<NX, NU> {
    /// `count` constraints, all zero.
    pub fn zeros(count: usize) -> Self {
        assert!(count <= MAX_CONSTRAINTS, "at most {MAX_CONSTRAINTS}");
        Self {
            count,
            value: [0.0; MAX_CONSTRAINTS],
            d_x: [SVector::zeros(); MAX_CONSTRAINTS],
            d_u: [SVector::zeros(); MAX_CONSTRAINTS],
        }
    }
}

/// What evaluates a model's constraints, in the model's own coordinates:
/// called on the optimizer thread in every iteration, so it must not
/// allocate.
pub trait ConstraintFunctions<const NX: usize, const NU: usize>: Send + Sync {
    /// g(x, u) and its Jacobians.
    fn path(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> Linearized<NX, NU>;
    /// g_N(x) and its Jacobian.
    fn terminal(&self, x: &SVector<f64, NX>) -> Linearized<NX, NU>;
    /// g(x, u) alone, without its Jacobians (the first `counts().0` values):
    /// what the fast loop measures a sample against, each tick.
    fn path_values(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> [f64; MAX_CONSTRAINTS];
    /// How many path and terminal constraints.
    fn counts(&self) -> (usize, usize);
    /// The terminal constraints' names (for a message that names one).
    fn terminal_names(&self) -> Vec<&'static str> {
        Vec::new()
    }
}

/// ψ summed over one stage's constraints, expanded to second order in
/// (x, u).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StagePenalty<const NX: usize, const NU: usize> {
    /// ψ.
    pub value: f64,
    /// ψₓ.
    pub x: SVector<f64, NX>,
    /// ψ_u.
    pub u: SVector<f64, NU>,
    /// ψₓₓ.
    pub xx: SMatrix<f64, NX, NX>,
    /// ψ_ux.
    pub ux: SMatrix<f64, NU, NX>,
    /// ψ_uu.
    pub uu: SMatrix<f64, NU, NU>,
}

impl<const NX: usize, const NU: usize> StagePenalty<NX, NU> {
    /// No penalty.
    pub fn zeros() -> Self {
        Self {
            value: 0.0,
            x: SVector::zeros(),
            u: SVector::zeros(),
            xx: SMatrix::zeros(),
            ux: SMatrix::zeros(),
            uu: SMatrix::zeros(),
        }
    }
}

/// A model's path and terminal constraints with their weights (∞: hard),
/// in the solver's coordinates x − origin.
#[derive(Clone)]
pub struct PathConstraints<const NX: usize, const NU: usize> {
    functions: Arc<dyn ConstraintFunctions<NX, NU>>,
    /// The L1 weight of each path constraint (∞: hard).
    pub path_weight: [f64; MAX_CONSTRAINTS],
    /// The L1 weight of each terminal constraint (∞: hard).
    pub terminal_weight: [f64; MAX_CONSTRAINTS],
    origin: SVector<f64, NX>,
}

impl<const NX: usize, const NU: usize> std::fmt::Debug for PathConstraints<NX, NU> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PathConstraints")
            .field("counts", &self.functions.counts())
            .field("origin", &self.origin)
            .finish()
    }
}

impl<const NX: usize, const NU: usize> PathConstraints<NX, NU> {
    /// The constraints `functions` evaluates, weighted by `path_weight` and
    /// `terminal_weight` (one per constraint; the rest unused).
    pub fn new(
        functions: Arc<dyn ConstraintFunctions<NX, NU>>,
        path_weight: [f64; MAX_CONSTRAINTS],
        terminal_weight: [f64; MAX_CONSTRAINTS],
    ) -> Self {
        Self {
            functions,
            path_weight,
            terminal_weight,
            origin: SVector::zeros(),
        }
    }

    /// The solver's coordinates become x − `x_ref`.
    pub fn retarget(&mut self, x_ref: &SVector<f64, NX>) {
        self.origin = *x_ref;
    }

    /// The constraints at stage `i` of `n` (solver coordinates): the path
    /// constraints at (x, u) for i < N, the terminal ones at x for i = N.
    fn at(
        &self,
        i: usize,
        n: usize,
        x: &SVector<f64, NX>,
        u: Option<&SVector<f64, NU>>,
    ) -> Lin<'_, NX, NU> {
        let x = x + self.origin;
        match (i < n, u) {
            (true, Some(u)) => {
                let mut g = self.functions.path(&x, u);
                if i == 0 {
                    // x₀ is given: a constraint u₀ cannot move is no
                    // constraint there (−∞: never active), so a start that
                    // breaks it still has a plan.
                    for j in 0..g.count {
                        if g.d_u[j].iter().all(|d| *d == 0.0) {
                            g.value[j] = f64::NEG_INFINITY;
                        }
                    }
                }
                (g, &self.path_weight)
            }
            _ => (self.functions.terminal(&x), &self.terminal_weight),
        }
    }

    /// ψ at stage `i` of `n` with the multipliers `nu` and penalty `rho`,
    /// added into `p`.
    #[allow(clippy::too_many_arguments)]
    pub fn add_penalty(
        &self,
        i: usize,
        n: usize,
        x: &SVector<f64, NX>,
        u: Option<&SVector<f64, NU>>,
        nu: &[f64; MAX_CONSTRAINTS],
        rho: f64,
        p: &mut StagePenalty<NX, NU>,
    ) {
        let (g, w) = self.at(i, n, x, u);
        for j in 0..g.count {
            let (value, slope, curvature) = one(g.value[j], nu[j], rho, w[j]);
            let (gx, gu) = (&g.d_x[j], &g.d_u[j]);
            p.value += value;
            p.x += gx * slope;
            p.u += gu * slope;
            if curvature != 0.0 {
                p.xx += gx * gx.transpose() * curvature;
                p.ux += gu * gx.transpose() * curvature;
                p.uu += gu * gu.transpose() * curvature;
            }
        }
    }

    /// The multiplier update at stage `i`: ν ← clamp(ν + ρg, 0, w); returns
    /// how far it moved them, divided by ρ (in the constraints' units).
    pub fn update(
        &self,
        i: usize,
        n: usize,
        x: &SVector<f64, NX>,
        u: Option<&SVector<f64, NU>>,
        nu: &mut [f64; MAX_CONSTRAINTS],
        rho: f64,
    ) -> f64 {
        let (g, w) = self.at(i, n, x, u);
        let mut moved = 0.0_f64;
        for j in 0..g.count {
            let next = (nu[j] + rho * g.value[j]).clamp(0.0, w[j]);
            moved = moved.max((next - nu[j]).abs() / rho);
            nu[j] = next;
        }
        moved
    }

    /// The first hard terminal constraint `x` (in the model's own
    /// coordinates, whatever the origin) breaks: its name and value.
    pub fn beyond_hard(&self, x: &SVector<f64, NX>) -> Option<(&'static str, f64)> {
        let g = self.functions.terminal(x);
        let names = self.functions.terminal_names();
        (0..g.count)
            .find(|&j| self.terminal_weight[j] == f64::INFINITY && g.value[j] > 0.0)
            .map(|j| {
                (
                    names.get(j).copied().unwrap_or("a terminal constraint"),
                    g.value[j],
                )
            })
    }

    /// The largest value max(0, gⱼ(x, u)) of the path constraints at `x`
    /// and `u` in the model's own coordinates (x₀'s included): what a sample
    /// and the input applied to it break.
    pub fn crossing(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>) -> f64 {
        let count = self.functions.counts().0;
        let g = self.functions.path_values(x, u);
        g[..count].iter().fold(0.0, |m, v| m.max(*v))
    }

    /// The largest violation max(0, gⱼ) at stage `i`.
    pub fn violation(
        &self,
        i: usize,
        n: usize,
        x: &SVector<f64, NX>,
        u: Option<&SVector<f64, NU>>,
    ) -> f64 {
        let (g, _) = self.at(i, n, x, u);
        g.value[..g.count].iter().fold(0.0, |m, v| m.max(*v))
    }
}

/// The constraints at a stage and the weights that go with them.
type Lin<'a, const NX: usize, const NU: usize> = (Linearized<NX, NU>, &'a [f64; MAX_CONSTRAINTS]);

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector1, Vector2};

    /// g₁ = x₀² + u₀ − 1 and g₂ = 2x₁ − u₀ + 0.5 on the path, g_N = x₀ + x₁ at
    /// the end; `linear` replaces g₁'s x₀² by 3x₀.
    struct Two {
        linear: bool,
    }

    impl ConstraintFunctions<2, 1> for Two {
        fn path(&self, x: &SVector<f64, 2>, u: &SVector<f64, 1>) -> Linearized<2, 1> {
            let mut g = Linearized::zeros(2);
            let (q, dq) = match self.linear {
                true => (3.0 * x[0], 3.0),
                false => (x[0] * x[0], 2.0 * x[0]),
            };
            g.value[0] = q + u[0] - 1.0;
            g.d_x[0] = Vector2::new(dq, 0.0);
            g.d_u[0] = Vector1::new(1.0);
            g.value[1] = 2.0 * x[1] - u[0] + 0.5;
            g.d_x[1] = Vector2::new(0.0, 2.0);
            g.d_u[1] = Vector1::new(-1.0);
            g
        }
        fn terminal(&self, x: &SVector<f64, 2>) -> Linearized<2, 1> {
            let mut g = Linearized::zeros(1);
            g.value[0] = x[0] + x[1];
            g.d_x[0] = Vector2::new(1.0, 1.0);
            g
        }
        fn path_values(&self, x: &SVector<f64, 2>, u: &SVector<f64, 1>) -> [f64; MAX_CONSTRAINTS] {
            self.path(x, u).value
        }
        fn counts(&self) -> (usize, usize) {
            (2, 1)
        }
    }

    fn constraints(linear: bool, w: f64) -> PathConstraints<2, 1> {
        PathConstraints::new(
            Arc::new(Two { linear }),
            [w; MAX_CONSTRAINTS],
            [w; MAX_CONSTRAINTS],
        )
    }

    fn penalty(
        c: &PathConstraints<2, 1>,
        x: &SVector<f64, 2>,
        u: &SVector<f64, 1>,
    ) -> StagePenalty<2, 1> {
        let mut p = StagePenalty::zeros();
        let nu = [0.5, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        c.add_penalty(0, 10, x, Some(u), &nu, 40.0, &mut p);
        p
    }

    /// ψₓ and ψ_u are central differences of ψ for a nonlinear g, in every
    /// piece of ψ (slack, quadratic, past a soft weight); for a linear g the
    /// Gauss-Newton Hessian is exact, so each block is a central difference
    /// of the gradient.
    #[test]
    fn the_penalty_derivatives_match_central_differences() {
        let h = 1e-6;
        for w in [f64::INFINITY, 15.0] {
            for (x, u) in [
                (Vector2::new(0.3, -0.8), Vector1::new(0.2)),
                (Vector2::new(1.2, 0.4), Vector1::new(0.1)),
                (Vector2::new(-0.9, 0.7), Vector1::new(-0.6)),
            ] {
                for linear in [false, true] {
                    let c = constraints(linear, w);
                    let p = penalty(&c, &x, &u);
                    for j in 0..2 {
                        let e = Vector2::from_fn(|i, _| h * (i == j) as u8 as f64);
                        let (plus, minus) = (penalty(&c, &(x + e), &u), penalty(&c, &(x - e), &u));
                        let fd = (plus.value - minus.value) / (2.0 * h);
                        assert!(
                            (fd - p.x[j]).abs() < 1e-4,
                            "{x} {u} ψx[{j}]: {fd} vs {}",
                            p.x[j]
                        );
                        if linear {
                            let xx = (plus.x - minus.x) / (2.0 * h);
                            let ux = (plus.u - minus.u) / (2.0 * h);
                            assert!((xx - p.xx.column(j)).amax() < 1e-3, "{xx} vs {}", p.xx);
                            assert!((ux[0] - p.ux[(0, j)]).abs() < 1e-3, "{ux} vs {}", p.ux);
                        }
                    }
                    let e = Vector1::new(h);
                    let (plus, minus) = (penalty(&c, &x, &(u + e)), penalty(&c, &x, &(u - e)));
                    let fd = (plus.value - minus.value) / (2.0 * h);
                    assert!((fd - p.u[0]).abs() < 1e-4, "ψu: {fd} vs {}", p.u[0]);
                    if linear {
                        let uu = (plus.u[0] - minus.u[0]) / (2.0 * h);
                        assert!((uu - p.uu[(0, 0)]).abs() < 1e-3, "{uu} vs {}", p.uu);
                    }
                }
            }
        }
    }

    /// min (u − 2)² subject to x₀² + u − 1 ≤ 0 at x₀ = 0.5 (so u ≤ 0.75):
    /// minimizing J + ψ in u and updating ν reaches u = 0.75 with the closed
    /// form's multiplier ν = 2(2 − 0.75) = 2.5; the origin shifts x.
    #[test]
    fn updates_reach_the_closed_form_multiplier() {
        let mut c = constraints(false, f64::INFINITY);
        c.retarget(&Vector2::new(0.25, 0.0));
        let x = Vector2::new(0.25, -5.0); // x₀ + origin = 0.5; g₂ stays slack
        let (mut nu, rho) = ([0.0; MAX_CONSTRAINTS], 10.0);
        let mut u = Vector1::new(0.0);
        for _ in 0..60 {
            for _ in 0..20 {
                let mut p = StagePenalty::zeros();
                c.add_penalty(0, 10, &x, Some(&u), &nu, rho, &mut p);
                u[0] -= (2.0 * (u[0] - 2.0) + p.u[0]) / (2.0 + p.uu[(0, 0)]);
            }
            c.update(0, 10, &x, Some(&u), &mut nu, rho);
        }
        assert!((u[0] - 0.75).abs() < 1e-9, "u {u}");
        assert!((nu[0] - 2.5).abs() < 1e-9, "ν {nu:?}");
        assert_eq!(nu[1], 0.0, "the slack constraint has no multiplier");
        assert!(c.violation(0, 10, &x, Some(&u)) < 1e-9);
        // At the last stage the terminal constraint x₀ + x₁ ≤ 0 counts alone.
        assert!((c.violation(10, 10, &Vector2::new(1.0, 0.0), None) - 1.25).abs() < 1e-12);
    }
}
