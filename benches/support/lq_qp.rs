//! The paper's LQ OCP written as a sparse QP and solved by Clarabel: the peer
//! our Riccati solver is timed and checked against.
//!
//! Variables z = (x₀ … x_N, u₀ … u_{N−1}); J = Σ xᵢᵀQd xᵢ + 2xᵢᵀNd uᵢ + uᵢᵀRd uᵢ
//! + x_NᵀP x_N = ½ zᵀ(2H)z; equalities x₀ = x̂ and x_{i+1} − A xᵢ − B uᵢ = 0.
//!
//! The problem's state bounds are the inequalities lo ≤ xᵢ ≤ hi at i = 1 … N,
//! each finite side a row of the nonnegative cone.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};
use rhcd::ocp::{Problem, QuadraticCost, ZeroOrderHold};

const NX: usize = 4;
const NU: usize = 2;

/// The QP data of one problem; `b` holds x̂ in its first rows.
pub struct LqQp {
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    n: usize,
    /// Rows of `a` (after the equalities) that are inequalities.
    bounded: usize,
}

impl LqQp {
    /// Builds the QP of `prob` (its dynamics, ZOH cost and terminal weight).
    pub fn new(prob: &Problem<ZeroOrderHold<NX, NU>, QuadraticCost<NX, NU>, NX, NU>) -> Self {
        let n = prob.steps;
        let (xs, nz) = (NX * (n + 1), NX * (n + 1) + NU * n);
        let (xi, ui) = (|i: usize| NX * i, |i: usize| xs + NU * i);
        let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
        let mut upper = |r: usize, c: usize, v: f64| {
            if r <= c && v != 0.0 {
                pi.push(r);
                pj.push(c);
                pv.push(2.0 * v);
            }
        };
        let c = prob.dynamics.cost;
        for i in 0..n {
            for r in 0..NX {
                for s in 0..NX {
                    upper(xi(i) + r, xi(i) + s, c.q[(r, s)]);
                }
                for s in 0..NU {
                    upper(xi(i) + r, ui(i) + s, c.n[(r, s)]);
                }
            }
            for r in 0..NU {
                for s in 0..NU {
                    upper(ui(i) + r, ui(i) + s, c.r[(r, s)]);
                }
            }
        }
        for r in 0..NX {
            for s in 0..NX {
                upper(xi(n) + r, xi(n) + s, prob.cost.terminal.p[(r, s)]);
            }
        }
        let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
        let mut entry = |r: usize, c: usize, v: f64| {
            if v != 0.0 {
                ai.push(r);
                aj.push(c);
                av.push(v);
            }
        };
        for r in 0..NX {
            entry(r, xi(0) + r, 1.0);
        }
        let (ad, bd) = (prob.dynamics.a, prob.dynamics.b);
        for i in 0..n {
            let row = NX * (i + 1);
            for r in 0..NX {
                entry(row + r, xi(i + 1) + r, 1.0);
                for s in 0..NX {
                    entry(row + r, xi(i) + s, -ad[(r, s)]);
                }
                for s in 0..NU {
                    entry(row + r, ui(i) + s, -bd[(r, s)]);
                }
            }
        }
        // Ax + s = b with s ≥ 0: x ≤ hi is (+1, hi), x ≥ lo is (−1, −lo).
        let mut b = vec![0.0; xs];
        if let Some(sb) = &prob.state_bounds {
            for i in 1..=n {
                for j in 0..NX {
                    for (sign, bound) in [(1.0, sb.hi[j]), (-1.0, sb.lo[j])] {
                        if bound.is_finite() {
                            entry(b.len(), xi(i) + j, sign);
                            b.push(sign * bound);
                        }
                    }
                }
            }
        }
        Self {
            p: CscMatrix::new_from_triplets(nz, nz, pi, pj, pv),
            q: vec![0.0; nz],
            a: CscMatrix::new_from_triplets(b.len(), nz, ai, aj, av),
            bounded: b.len() - xs,
            b,
            n,
        }
    }

    /// Solves from `x0` (setting up Clarabel from scratch) and returns u*₀.
    pub fn first_input(&mut self, x0: &[f64; NX]) -> [f64; NU] {
        self.solve(x0).1
    }

    /// Solves from `x0` (setting up Clarabel from scratch) and returns J
    /// and u*₀.
    pub fn solve(&mut self, x0: &[f64; NX]) -> (f64, [f64; NU]) {
        self.b[..NX].copy_from_slice(x0);
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(1e-10)
            .tol_gap_rel(1e-10)
            .tol_feas(1e-10)
            .build()
            .unwrap();
        let equalities = self.b.len() - self.bounded;
        let mut cones = vec![SupportedConeT::ZeroConeT(equalities)];
        if self.bounded > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(self.bounded));
        }
        let mut solver =
            DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &cones, settings).unwrap();
        solver.solve();
        let u0 = NX * (self.n + 1);
        (
            solver.solution.obj_val,
            [solver.solution.x[u0], solver.solution.x[u0 + 1]],
        )
    }
}
