//! How a closed-loop run is scored, the same way by both drivers: the
//! simulator integrates it over its trace, the daemon's reporter over the
//! ticks it records; and what oscillation a recorded [`Trace`] has left.

use crate::trace::Trace;
use nalgebra::{SMatrix, SVector};
use std::sync::Arc;

/// The integrand ℓ(x, r, u) of the closed-loop cost ∫ ℓ dt a run is scored
/// by, for the set point r = (pₓ, 0, p_y, 0) the fast loop regulates to at
/// that tick (for the paper: (x − r)ᵀQ(x − r) + uᵀRu).
pub type ClosedLoopCost<const NX: usize, const NU: usize> =
    Arc<dyn Fn(&SVector<f64, NX>, &nalgebra::Vector4<f64>, &SVector<f64, NU>) -> f64 + Send + Sync>;

/// eᵀQe + uᵀRu for a tracking error e: the integrand of the closed-loop cost
/// (not the OCP's discretized stage cost, which integrates it over a step).
pub fn tracking_integrand<const NX: usize, const NU: usize>(
    q: &SMatrix<f64, NX, NX>,
    r: &SMatrix<f64, NU, NU>,
    e: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> f64 {
    (e.transpose() * q * e)[(0, 0)] + (u.transpose() * r * u)[(0, 0)]
}

/// max |`column`| over the last `seconds` of a recorded run: the amplitude
/// left at its end (the paper's oscillation criterion); None when the trace
/// has no such column.
pub fn tail_max(trace: &Trace, column: &str, seconds: f64) -> Option<f64> {
    let (t, v) = (trace.column("t")?, trace.column(column)?);
    Some(tail_max_of(&t, &v, seconds))
}

/// max |v| over the samples whose time is within `seconds` of the last one.
fn tail_max_of(t: &[f64], v: &[f64], seconds: f64) -> f64 {
    let end = t.last().copied().unwrap_or(0.0);
    t.iter()
        .zip(v)
        .filter(|(t, _)| **t >= end - seconds)
        .fold(0.0, |m, (_, v)| m.max(v.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn integrand_is_the_two_quadratic_forms() {
        let q = Matrix2::new(2.0, 0.5, 0.5, 1.0);
        let r = Matrix2::new(3.0, 0.0, 0.0, 4.0);
        let (e, u) = (Vector2::new(1.0, -2.0), Vector2::new(0.5, 1.0));
        // By hand: eᵀQe = 2 − 2·0.5·2 + 4 = 4; uᵀRu = 0.75 + 4 = 4.75.
        assert!((tracking_integrand(&q, &r, &e, &u) - 8.75).abs() < 1e-15);
    }

    #[test]
    fn a_traces_tail_is_read_from_its_time_column() {
        let mut trace = Trace::new(vec!["t".into(), "x2".into()], 3);
        for row in [[0.0, 4.0], [1.0, -0.5], [2.0, 0.25]] {
            trace.push(&row);
        }
        assert_eq!(tail_max(&trace, "x2", 1.0), Some(0.5));
        assert_eq!(tail_max(&trace, "x4", 1.0), None);
    }

    #[test]
    fn tail_max_looks_only_at_the_last_seconds() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let v = [-9.0, 5.0, -0.5, 0.25, -0.1];
        assert_eq!(tail_max_of(&t, &v, 2.0), 0.5);
        assert_eq!(tail_max_of(&t, &v, 10.0), 9.0);
        assert_eq!(tail_max_of(&[], &[], 1.0), 0.0);
    }
}
