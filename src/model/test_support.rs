//! What the derivative tests of the models and of their discretizations
//! share: a unicycle, a point away from every symmetry, and the check every
//! analytic derivative is tested against (central differences, column by
//! column).

use super::{Unicycle, UnicycleParams};
use nalgebra::{SMatrix, SVector};

/// A unicycle with unequal mass, inertia and L_a, so that no term cancels.
pub(crate) fn robot() -> Unicycle {
    Unicycle {
        params: UnicycleParams {
            mass: 2.0,
            inertia: 0.3,
            la: 0.4,
        },
    }
}

/// A state, an input and a costate with no zero or repeated component.
pub(crate) fn point() -> (SVector<f64, 5>, SVector<f64, 2>, SVector<f64, 5>) {
    (
        SVector::from([0.3, -1.2, 0.7, 1.5, -0.8]),
        SVector::from([0.9, -0.4]),
        SVector::from([0.5, -1.1, 0.2, 0.8, -0.3]),
    )
}

/// Asserts that `jacobian` is ∂g/∂z at `z`: each column within `tolerance`
/// (max norm) of (g(z + e·eⱼ) − g(z − e·eⱼ)) / 2e. `what` names the matrix
/// in the message of a column that is off.
pub(crate) fn assert_central_differences<const M: usize, const N: usize>(
    g: impl Fn(&SVector<f64, N>) -> SVector<f64, M>,
    z: &SVector<f64, N>,
    jacobian: &SMatrix<f64, M, N>,
    e: f64,
    tolerance: f64,
    what: &str,
) {
    for j in 0..N {
        let mut d = SVector::<f64, N>::zeros();
        d[j] = e;
        let col = (g(&(z + d)) - g(&(z - d))) / (2.0 * e);
        let off = (col - jacobian.column(j)).amax();
        assert!(off < tolerance, "{what} column {j}: off by {off}");
    }
}
