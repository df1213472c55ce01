//! The terminal weight P: the CARE solution, or Chen & Allgöwer's Lyapunov
//! equation (paper ref. \[10\], eq. 9)
//!
//! ```text
//! (A_K + κI)ᵀP + P(A_K + κI) = −(Q + KᵀRK),   A_K = A − BK,   0 ≤ κ < −max Re λ(A_K)
//! ```
//!
//! with K the LQR gain (u = −Kx). These run once at start-up on small dense
//! matrices, so they use nalgebra's dynamic matrices.

use nalgebra::{DMatrix, SMatrix};

/// Why no terminal weight could be computed.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum TerminalError {
    /// κ must satisfy 0 ≤ κ < −max Re λ(A_K).
    #[error(
        "kappa = {kappa} is out of range: need 0 <= kappa < {bound:.6} (= -max Re eig(A - BK))"
    )]
    KappaOutOfRange {
        /// The configured κ.
        kappa: f64,
        /// −max Re λ(A_K).
        bound: f64,
    },
    /// The Hamiltonian matrix has eigenvalues on the imaginary axis or the
    /// pair (A, B) is not stabilizable.
    #[error("the CARE has no stabilizing solution")]
    NoStabilizingSolution,
    /// The Lyapunov equation is singular.
    #[error("the Lyapunov equation has no unique solution")]
    SingularLyapunov,
}

/// The stabilizing solution X of AᵀX + XA − XBR⁻¹BᵀX + Q = 0.
///
/// Uses the matrix sign function of the Hamiltonian H = [[A, −BR⁻¹Bᵀ], [−Q, −Aᵀ]]
/// (Newton iteration with determinant scaling): the stable invariant subspace
/// [I; X] is the null space of sign(H) + I.
pub fn care<const NX: usize, const NU: usize>(
    a: &SMatrix<f64, NX, NX>,
    b: &SMatrix<f64, NX, NU>,
    q: &SMatrix<f64, NX, NX>,
    r: &SMatrix<f64, NU, NU>,
) -> Result<SMatrix<f64, NX, NX>, TerminalError> {
    let r_inv = r
        .try_inverse()
        .ok_or(TerminalError::NoStabilizingSolution)?;
    let g = b * r_inv * b.transpose();
    let n = NX;
    let mut z = DMatrix::<f64>::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(a);
    z.view_mut((0, n), (n, n)).copy_from(&(-g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-q));
    z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let mut converged = false;
    for _ in 0..100 {
        let det = z.determinant().abs();
        if !det.is_finite() || det == 0.0 {
            return Err(TerminalError::NoStabilizingSolution);
        }
        let c = det.powf(-1.0 / (2 * n) as f64);
        let inv = (&z * c)
            .try_inverse()
            .ok_or(TerminalError::NoStabilizingSolution)?;
        let next = (&z * c + inv) * 0.5;
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if change < 1e-14 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(TerminalError::NoStabilizingSolution);
    }
    // [W12; W22 + I] X = −[W11 + I; W21]
    let mut lhs = DMatrix::<f64>::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(z.view((n, n), (n, n)) + DMatrix::identity(n, n)));
    let mut rhs = DMatrix::<f64>::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(z.view((0, 0), (n, n)) + DMatrix::identity(n, n))));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-z.view((n, 0), (n, n))));
    let x = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|_| TerminalError::NoStabilizingSolution)?;
    let x = (&x + x.transpose()) * 0.5;
    let x = SMatrix::<f64, NX, NX>::from_iterator(x.iter().copied());
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(TerminalError::NoStabilizingSolution)
    }
}

/// The LQR gain K = R⁻¹BᵀX of the CARE solution X (u = −Kx).
pub fn lqr_gain<const NX: usize, const NU: usize>(
    b: &SMatrix<f64, NX, NU>,
    r: &SMatrix<f64, NU, NU>,
    x: &SMatrix<f64, NX, NX>,
) -> SMatrix<f64, NU, NX> {
    r.cholesky()
        .expect("R is positive definite (validated)")
        .solve(&(b.transpose() * x))
}

/// The largest real part of the eigenvalues of `m`.
pub fn max_real_eigenvalue<const NX: usize>(m: &SMatrix<f64, NX, NX>) -> f64 {
    DMatrix::from_iterator(NX, NX, m.iter().copied())
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Solves ĀᵀP + PĀ = −C by its Kronecker form (I⊗Āᵀ + Āᵀ⊗I) vec P = −vec C.
pub fn lyapunov<const NX: usize>(
    abar: &SMatrix<f64, NX, NX>,
    c: &SMatrix<f64, NX, NX>,
) -> Result<SMatrix<f64, NX, NX>, TerminalError> {
    let at = DMatrix::from_iterator(NX, NX, abar.transpose().iter().copied());
    let eye = DMatrix::<f64>::identity(NX, NX);
    let op = eye.kronecker(&at) + at.kronecker(&eye);
    let rhs = -DMatrix::from_iterator(NX * NX, 1, c.iter().copied());
    let p = op.lu().solve(&rhs).ok_or(TerminalError::SingularLyapunov)?;
    let p = SMatrix::<f64, NX, NX>::from_iterator(p.iter().copied());
    Ok((p + p.transpose()) * 0.5)
}

/// Chen & Allgöwer's terminal weight with the LQR gain and margin κ.
pub fn chen_allgower<const NX: usize, const NU: usize>(
    a: &SMatrix<f64, NX, NX>,
    b: &SMatrix<f64, NX, NU>,
    q: &SMatrix<f64, NX, NX>,
    r: &SMatrix<f64, NU, NU>,
    kappa: f64,
) -> Result<SMatrix<f64, NX, NX>, TerminalError> {
    let k = lqr_gain(b, r, &care(a, b, q, r)?);
    let a_k = a - b * k;
    let bound = -max_real_eigenvalue(&a_k);
    if !(0.0..bound).contains(&kappa) {
        return Err(TerminalError::KappaOutOfRange { kappa, bound });
    }
    let abar = a_k + SMatrix::<f64, NX, NX>::identity() * kappa;
    lyapunov(&abar, &(q + k.transpose() * r * k))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{DoubleIntegrator, LinearModel};

    fn paper() -> (
        SMatrix<f64, 4, 4>,
        SMatrix<f64, 4, 2>,
        SMatrix<f64, 4, 4>,
        SMatrix<f64, 2, 2>,
    ) {
        let m = DoubleIntegrator;
        (m.a(), m.b(), SMatrix::identity(), SMatrix::identity())
    }

    #[test]
    fn care_matches_the_double_integrator_closed_form() {
        // Per axis, with q = diag(1, 1) and r = 1: X = [[√3, 1], [1, √3]], K = [1, √3].
        let (a, b, q, r) = paper();
        let x = care(&a, &b, &q, &r).unwrap();
        let s3 = 3f64.sqrt();
        for (i, j, want) in [
            (0, 0, s3),
            (0, 1, 1.0),
            (1, 1, s3),
            (2, 2, s3),
            (2, 3, 1.0),
            (0, 2, 0.0),
        ] {
            assert!(
                (x[(i, j)] - want).abs() < 1e-10,
                "X[{i},{j}] = {}",
                x[(i, j)]
            );
        }
        let residual =
            a.transpose() * x + x * a - x * b * r.try_inverse().unwrap() * b.transpose() * x + q;
        assert!(
            residual.norm() <= 1e-9 * x.norm(),
            "CARE residual {}",
            residual.norm()
        );
        let k = lqr_gain(&b, &r, &x);
        assert!((k[(0, 0)] - 1.0).abs() < 1e-10 && (k[(0, 1)] - s3).abs() < 1e-10);
    }

    #[test]
    fn chen_allgower_satisfies_its_lyapunov_equation() {
        let (a, b, q, r) = paper();
        let kappa = 0.1;
        let p = chen_allgower(&a, &b, &q, &r, kappa).unwrap();
        let k = lqr_gain(&b, &r, &care(&a, &b, &q, &r).unwrap());
        let abar = a - b * k + SMatrix::<f64, 4, 4>::identity() * kappa;
        let rhs = q + k.transpose() * r * k;
        let residual = abar.transpose() * p + p * abar + rhs;
        assert!(
            residual.norm() <= 1e-9 * rhs.norm(),
            "residual {}",
            residual.norm()
        );
        // κ > 0 makes P strictly larger than the CARE solution.
        let x = care(&a, &b, &q, &r).unwrap();
        assert!((p - x).symmetric_eigenvalues().min() > 0.0);
    }

    #[test]
    fn kappa_bound_is_minus_the_closed_loop_real_part() {
        // A_K per axis has s² + √3 s + 1 = 0: Re λ = −√3/2.
        let (a, b, q, r) = paper();
        let err = chen_allgower(&a, &b, &q, &r, 0.9).unwrap_err();
        match err {
            TerminalError::KappaOutOfRange { bound, .. } => {
                assert!((bound - 3f64.sqrt() / 2.0).abs() < 1e-9, "bound {bound}")
            }
            other => panic!("unexpected {other}"),
        }
        assert!(chen_allgower(&a, &b, &q, &r, -0.1).is_err());
    }
}
