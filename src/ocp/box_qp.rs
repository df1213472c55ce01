//! min ½ dᵀH d + gᵀd subject to lo ≤ d ≤ hi, for the few inputs of a step.
//!
//! With H positive definite the minimum is unique and has some active set:
//! each input at its lower bound, at its upper bound, or free. For NU inputs
//! there are 3^NU such sets — 9 for two inputs — so trying each (free block
//! solved exactly, the rest fixed) and keeping the best feasible one is exact
//! and cheaper than an iterative projected-Newton method at this size.

use nalgebra::{SMatrix, SVector};

/// The minimizer and which inputs are free (not on a bound) there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxQpSolution<const NU: usize> {
    /// d*.
    pub d: SVector<f64, NU>,
    /// free[i]: input i is strictly inside its bounds.
    pub free: [bool; NU],
}

/// H with the fixed rows and columns replaced by the identity: its inverse
/// maps the free block exactly and leaves fixed components at zero.
pub fn masked<const NU: usize>(
    h: &SMatrix<f64, NU, NU>,
    free: &[bool; NU],
) -> SMatrix<f64, NU, NU> {
    let mut m = *h;
    for i in 0..NU {
        if !free[i] {
            m.row_mut(i).fill(0.0);
            m.column_mut(i).fill(0.0);
            m[(i, i)] = 1.0;
        }
    }
    m
}

/// Solves the box QP; None when H (on the free block) is not positive definite.
pub fn solve<const NU: usize>(
    h: &SMatrix<f64, NU, NU>,
    g: &SVector<f64, NU>,
    lo: &SVector<f64, NU>,
    hi: &SVector<f64, NU>,
) -> Option<BoxQpSolution<NU>> {
    // The unconstrained minimizer, when inside the box, is the answer.
    let d = h.cholesky()?.solve(&(-g));
    if (0..NU).all(|i| d[i] > lo[i] && d[i] < hi[i]) {
        return Some(BoxQpSolution {
            d,
            free: [true; NU],
        });
    }
    let mut best: Option<(f64, BoxQpSolution<NU>)> = None;
    for code in 1..3usize.pow(NU as u32) {
        // Digit i of `code` in base 3: 0 free, 1 at lo, 2 at hi.
        let mut digits = code;
        let mut free = [true; NU];
        let mut d = SVector::<f64, NU>::zeros();
        for i in 0..NU {
            match digits % 3 {
                1 => (free[i], d[i]) = (false, lo[i]),
                2 => (free[i], d[i]) = (false, hi[i]),
                _ => {}
            }
            digits /= 3;
        }
        // Free block: H_ff d_f = −(g + H d_fixed)_f.
        let mut rhs = -(g + h * d);
        for i in 0..NU {
            if !free[i] {
                rhs[i] = 0.0;
            }
        }
        let d_free = masked(h, &free).cholesky()?.solve(&rhs);
        for i in 0..NU {
            if free[i] {
                d[i] = d_free[i];
            }
        }
        let feasible = (0..NU).all(|i| d[i] >= lo[i] - 1e-12 && d[i] <= hi[i] + 1e-12);
        if !feasible {
            continue;
        }
        let value = 0.5 * d.dot(&(h * d)) + g.dot(&d);
        if best.as_ref().is_none_or(|(v, _)| value < *v) {
            // Report an input sitting exactly on a bound as not free.
            for i in 0..NU {
                if free[i] && (d[i] <= lo[i] || d[i] >= hi[i]) {
                    free[i] = false;
                }
            }
            best = Some((value, BoxQpSolution { d, free }));
        }
    }
    best.map(|(_, s)| s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn matches_a_brute_force_grid_search() {
        let h = Matrix2::new(3.0, 1.2, 1.2, 2.0);
        let (lo, hi) = (Vector2::new(-0.5, -1.0), Vector2::new(0.4, 2.0));
        for g in [
            Vector2::new(4.0, -3.0),
            Vector2::new(-0.1, 0.2),
            Vector2::new(-5.0, -6.0),
        ] {
            let s = solve(&h, &g, &lo, &hi).unwrap();
            let f = |d: Vector2<f64>| 0.5 * d.dot(&(h * d)) + g.dot(&d);
            let mut best = f64::INFINITY;
            for a in 0..=300 {
                for b in 0..=300 {
                    let d = Vector2::new(
                        lo[0] + (hi[0] - lo[0]) * a as f64 / 300.0,
                        lo[1] + (hi[1] - lo[1]) * b as f64 / 300.0,
                    );
                    best = best.min(f(d));
                }
            }
            assert!(f(s.d) <= best + 1e-12, "g = {g}: {} vs grid {best}", f(s.d));
            assert!(f(s.d) >= best - 1e-3, "grid resolution");
        }
        // Unconstrained optimum inside the box: both free, d = −H⁻¹g.
        let g = Vector2::new(0.1, -0.2);
        let s = solve(&h, &g, &lo, &hi).unwrap();
        assert_eq!(s.free, [true, true]);
        assert!((s.d + h.try_inverse().unwrap() * g).amax() < 1e-14);
    }
}
