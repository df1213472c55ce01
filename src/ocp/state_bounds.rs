//! State bounds lo ≤ xᵢ ≤ hi on the grid states after x₀, hard or soft, by
//! an augmented Lagrangian: the solver minimizes J plus a penalty ψ per
//! bound, then moves each bound's multiplier ν to the penalty's slope and
//! solves again, until no multiplier moves.
//!
//! For a bound c(x) ≤ 0 (c = x − hi or lo − x) with multiplier ν ≥ 0,
//! penalty ρ and weight w (∞ for a hard bound), the penalty's slope in c is
//! clamp(ν + ρc, 0, w), and ψ is its integral:
//!
//! ```text
//! t = ν + ρc:   ψ = −ν²/2ρ                      t ≤ 0   (the bound is slack)
//!               ψ = (t² − ν²)/2ρ                0 < t ≤ w
//!               ψ = (w² − ν²)/2ρ + w(t − w)/ρ   t > w   (a soft bound, violated)
//! ```
//!
//! Once ν is the slope it is a Lagrange multiplier of the bound: the
//! multiplier update ν ← clamp(ν + ρc, 0, w) stops moving exactly at a KKT
//! point of the bounded problem, with ν·c = 0 for a hard bound and, for a
//! soft one, at a KKT point of J + w·max(0, c), the exact L1 penalty (a
//! violated soft bound has ν = w). ψ is then zero on every hard bound and
//! w·c on a violated soft one, so J + Σψ is the cost the plan is judged by.
//!
//! Why an augmented Lagrangian: it keeps DDP's backward pass as it is (ψ is
//! one more stage cost, its Hessian the diagonal ρ on the bounds near or
//! past activity), so the exact second-order terms and the NE sweep carry
//! over unchanged; a bound is met to the KKT tolerance without ρ → ∞; and a
//! warm start carries the multipliers of the previous plan, so a warm solve
//! usually needs no update at all.

use nalgebra::SVector;

/// The first penalty ρ of a solve; it grows tenfold whenever an update
/// leaves the bounds' residual above a quarter of the one before.
pub const RHO_START: f64 = 1e3;
/// The largest penalty ρ.
pub const RHO_MAX: f64 = 1e8;

/// lo ≤ x ≤ hi for the states x₁ … x_N (x₀ is given), in the model's own
/// coordinates; ±∞ leaves a side free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateBounds<const NX: usize> {
    /// Lower bounds.
    pub lo: SVector<f64, NX>,
    /// Upper bounds.
    pub hi: SVector<f64, NX>,
    /// The L1 weight w of each state's bounds (cost per unit of violation);
    /// ∞ makes them hard.
    pub weight: SVector<f64, NX>,
    /// The solver's coordinates are x − origin (see [`super::Problem::retarget`]).
    origin: SVector<f64, NX>,
}

/// ψ's value and its first and second derivatives in x, summed over one
/// state's bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penalty<const NX: usize> {
    /// ψ.
    pub value: f64,
    /// ψₓ.
    pub grad: SVector<f64, NX>,
    /// ψₓₓ, which is diagonal.
    pub hess: SVector<f64, NX>,
}

/// One bound's ψ, dψ/dc and d²ψ/dc² (see the module's documentation).
pub(super) fn one(c: f64, nu: f64, rho: f64, w: f64) -> (f64, f64, f64) {
    let t = nu + rho * c;
    if t <= 0.0 {
        (-nu * nu / (2.0 * rho), 0.0, 0.0)
    } else if t <= w {
        ((t * t - nu * nu) / (2.0 * rho), t, rho)
    } else {
        ((w * w - nu * nu) / (2.0 * rho) + w * (t - w) / rho, w, 0.0)
    }
}

impl<const NX: usize> StateBounds<NX> {
    /// The bounds lo ≤ x ≤ hi, each state's with weight `weight` (∞: hard).
    pub fn new(lo: SVector<f64, NX>, hi: SVector<f64, NX>, weight: SVector<f64, NX>) -> Self {
        Self {
            lo,
            hi,
            weight,
            origin: SVector::zeros(),
        }
    }

    /// The solver's coordinates become x − `x_ref`.
    pub fn retarget(&mut self, x_ref: &SVector<f64, NX>) {
        self.origin = *x_ref;
    }

    /// (c_lo, c_hi) of state `j` at `x` (solver coordinates): positive when
    /// violated; −∞ for a free side.
    fn violations(&self, x: &SVector<f64, NX>, j: usize) -> (f64, f64) {
        let v = x[j] + self.origin[j];
        (self.lo[j] - v, v - self.hi[j])
    }

    /// ψ at `x` with the multipliers `lo`, `hi` and penalty `rho`.
    pub fn penalty(
        &self,
        x: &SVector<f64, NX>,
        lo: &SVector<f64, NX>,
        hi: &SVector<f64, NX>,
        rho: f64,
    ) -> Penalty<NX> {
        let mut p = Penalty {
            value: 0.0,
            grad: SVector::zeros(),
            hess: SVector::zeros(),
        };
        for j in 0..NX {
            let (c_lo, c_hi) = self.violations(x, j);
            let w = self.weight[j];
            // A free side (±∞) is never active: its slope stays zero.
            let (v_lo, g_lo, h_lo) = if c_lo.is_finite() {
                one(c_lo, lo[j], rho, w)
            } else {
                (0.0, 0.0, 0.0)
            };
            let (v_hi, g_hi, h_hi) = if c_hi.is_finite() {
                one(c_hi, hi[j], rho, w)
            } else {
                (0.0, 0.0, 0.0)
            };
            p.value += v_lo + v_hi;
            p.grad[j] = g_hi - g_lo;
            p.hess[j] = h_lo + h_hi;
        }
        p
    }

    /// The multiplier update at `x`: ν ← clamp(ν + ρc, 0, w). Returns how far
    /// it moved the multipliers, divided by ρ (in the state's units: the
    /// violation of a hard bound, the slack of one whose multiplier goes).
    pub fn update(
        &self,
        x: &SVector<f64, NX>,
        lo: &mut SVector<f64, NX>,
        hi: &mut SVector<f64, NX>,
        rho: f64,
    ) -> f64 {
        let mut moved = 0.0_f64;
        for j in 0..NX {
            let (c_lo, c_hi) = self.violations(x, j);
            let w = self.weight[j];
            for (c, nu) in [(c_lo, &mut lo[j]), (c_hi, &mut hi[j])] {
                if c.is_finite() {
                    let next = (*nu + rho * c).clamp(0.0, w);
                    moved = moved.max((next - *nu).abs() / rho);
                    *nu = next;
                }
            }
        }
        moved
    }

    /// What [`StateBounds::update`] would move, without moving it: zero
    /// exactly at a KKT point of the bounds.
    pub fn residual(
        &self,
        x: &SVector<f64, NX>,
        lo: &SVector<f64, NX>,
        hi: &SVector<f64, NX>,
        rho: f64,
    ) -> f64 {
        let (mut lo, mut hi) = (*lo, *hi);
        self.update(x, &mut lo, &mut hi, rho)
    }

    /// The first hard bound `x` (in the model's own coordinates, whatever
    /// the origin) lies beyond: the state's index, and true for its upper
    /// bound.
    pub fn beyond_hard(&self, x: &SVector<f64, NX>) -> Option<(usize, bool)> {
        (0..NX)
            .filter(|&j| self.weight[j] == f64::INFINITY)
            .find_map(|j| {
                if x[j] < self.lo[j] {
                    Some((j, false))
                } else if x[j] > self.hi[j] {
                    Some((j, true))
                } else {
                    None
                }
            })
    }

    /// The largest violation of a bound at `x` (zero inside them).
    pub fn violation(&self, x: &SVector<f64, NX>) -> f64 {
        self.worst(x).map_or(0.0, |(_, c)| c)
    }

    /// The state whose bound `x` crosses most, and by how much (None inside
    /// them all).
    pub fn worst(&self, x: &SVector<f64, NX>) -> Option<(usize, f64)> {
        (0..NX)
            .map(|j| {
                let (c_lo, c_hi) = self.violations(x, j);
                (j, c_lo.max(c_hi))
            })
            .filter(|(_, c)| *c > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn bounds(w: f64) -> StateBounds<2> {
        StateBounds::new(
            Vector2::new(-1.0, f64::NEG_INFINITY),
            Vector2::new(0.5, 2.0),
            Vector2::new(w, w),
        )
    }

    /// ψₓ and ψₓₓ are central differences of ψ, in every piece of it: slack,
    /// quadratic, and past a soft bound's weight.
    #[test]
    fn the_penalty_derivatives_match_central_differences() {
        for w in [f64::INFINITY, 30.0] {
            let b = bounds(w);
            let (lo, hi) = (Vector2::new(2.0, 0.0), Vector2::new(5.0, 1.0));
            for x in [
                Vector2::new(0.3, 1.0),
                Vector2::new(0.52, 2.1),
                Vector2::new(-1.2, 3.0),
                Vector2::new(0.7, -4.0),
            ] {
                let p = b.penalty(&x, &lo, &hi, 100.0);
                for j in 0..2 {
                    let e = 1e-6 * Vector2::from_fn(|i, _| (i == j) as u8 as f64);
                    let (plus, minus) = (
                        b.penalty(&(x + e), &lo, &hi, 100.0),
                        b.penalty(&(x - e), &lo, &hi, 100.0),
                    );
                    let g = (plus.value - minus.value) / 2e-6;
                    let h = (plus.grad[j] - minus.grad[j]) / 2e-6;
                    assert!((g - p.grad[j]).abs() < 1e-5, "{x} {j}: {g} vs {}", p.grad);
                    assert!((h - p.hess[j]).abs() < 1e-3, "{x} {j}: {h} vs {}", p.hess);
                }
            }
        }
    }

    /// One variable, J = (x − 2)², x ≤ 0.5: minimizing J + ψ and updating ν
    /// reaches x = 0.5 with ν = 2(2 − 0.5) = 3, the multiplier of the closed
    /// form; soft with w = 1 < 3 it stops where J's slope is w: x = 1.5.
    #[test]
    fn updates_reach_the_closed_form_multiplier_and_the_l1_optimum() {
        for (w, x_want, nu_want) in [(f64::INFINITY, 0.5, 3.0), (1.0, 1.5, 1.0)] {
            let b = StateBounds::new(
                SVector::<f64, 1>::new(f64::NEG_INFINITY),
                SVector::<f64, 1>::new(0.5),
                SVector::<f64, 1>::new(w),
            );
            let (mut lo, mut hi, rho) = (SVector::zeros(), SVector::zeros(), 10.0);
            let mut x = SVector::<f64, 1>::new(0.0);
            for _ in 0..60 {
                // Newton on the piecewise quadratic J + ψ: exact in a few steps.
                for _ in 0..20 {
                    let p = b.penalty(&x, &lo, &hi, rho);
                    x[0] -= (2.0 * (x[0] - 2.0) + p.grad[0]) / (2.0 + p.hess[0]);
                }
                b.update(&x, &mut lo, &mut hi, rho);
            }
            assert!((x[0] - x_want).abs() < 1e-9, "w {w}: x {x}");
            assert!((hi[0] - nu_want).abs() < 1e-9, "w {w}: ν {hi}");
            assert!(b.residual(&x, &lo, &hi, rho) < 1e-9);
            // At the solution ψ is 0 on a hard bound, w·c on a violated soft one.
            let psi = b.penalty(&x, &lo, &hi, rho).value;
            let l1 = if w.is_finite() {
                w * (x_want - 0.5)
            } else {
                0.0
            };
            assert!((psi - l1).abs() < 1e-9, "w {w}: ψ {psi}");
        }
    }

    /// A free side never counts, and the origin moves the bounds with it.
    #[test]
    fn free_sides_and_the_origin() {
        let mut b = bounds(f64::INFINITY);
        assert_eq!(b.violation(&Vector2::new(0.0, -1e9)), 0.0);
        assert_eq!(b.violation(&Vector2::new(0.75, 0.0)), 0.25);
        b.retarget(&Vector2::new(0.25, 0.0));
        assert_eq!(b.violation(&Vector2::new(0.5, 0.0)), 0.25);
    }
}
