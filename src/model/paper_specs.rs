//! The paper's two models through the same interface as every other: their
//! vector fields written once over a generic [`Scalar`], so that their
//! hand-written derivatives (kept: the DDP of the unicycle is measured
//! faster with them) are checked against the automatic ones.

use super::spec::{ModelSpec, Parameter, Scalar, Var};
use super::{DoubleIntegrator, Model, Unicycle, UnicycleParams};
use nalgebra::{SVector, Vector2, Vector4};

impl ModelSpec<5, 2, 4> for Unicycle {
    const KIND: &'static str = "unicycle";
    const SUMMARY: &'static str =
        "the paper's unicycle driven by force F and torque tau, regulated at its output point";
    const STATES: [Var; 5] = [
        Var::new("x", "m"),
        Var::new("y", "m"),
        Var::new("theta", "rad"),
        Var::new("v", "m/s"),
        Var::new("omega", "rad/s"),
    ];
    const INPUTS: [Var; 2] = [Var::new("F", "N"), Var::new("tau", "N m")];
    const OUTPUTS: [Var; 4] = [
        Var::new("x1", "m"),
        Var::new("x2", "m/s"),
        Var::new("x3", "m"),
        Var::new("x4", "m/s"),
    ];
    const PARAMETERS: &'static [Parameter] = &[
        Parameter {
            name: "mass",
            default: 1.0,
            unit: "kg",
            meaning: "mass M",
            range: (0.01, 1000.0),
        },
        Parameter {
            name: "inertia",
            default: 1.0,
            unit: "kg m^2",
            meaning: "moment of inertia J about the vertical axis",
            range: (1e-4, 1000.0),
        },
        Parameter {
            name: "la",
            default: 0.25,
            unit: "m",
            meaning: "distance L_a of the output point ahead of the axle",
            range: (0.01, 10.0),
        },
    ];
    const SETPOINT: &'static [Var] = &[Var::new("p_x", "m"), Var::new("p_y", "m")];
    const ANGLES: &'static [usize] = &[2];
    const DISTURBED: &'static [usize] = &[3, 4];

    fn new(p: &[f64]) -> Result<Self, String> {
        Ok(Unicycle {
            params: UnicycleParams {
                mass: p[0],
                inertia: p[1],
                la: p[2],
            },
        })
    }

    fn f<S: Scalar>(&self, s: &SVector<S, 5>, u: &SVector<S, 2>) -> SVector<S, 5> {
        let (sn, c) = (s[2].sin(), s[2].cos());
        SVector::from([
            s[3] * c,
            s[3] * sn,
            s[4],
            u[0] / self.params.mass,
            u[1] / self.params.inertia,
        ])
    }

    fn output<S: Scalar>(&self, s: &SVector<S, 5>) -> SVector<S, 4> {
        let la = self.params.la;
        let (sn, c) = (s[2].sin(), s[2].cos());
        let (v, w) = (s[3], s[4]);
        SVector::from([
            s[0] + c * la,
            v * c - w * sn * la,
            s[1] + sn * la,
            v * sn + w * c * la,
        ])
    }

    fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, 5> {
        SVector::from([r[0], r[1], 0.0, 0.0, 0.0])
    }

    fn point(&self, x: &SVector<f64, 5>) -> Vector4<f64> {
        self.output(x)
    }
}

impl ModelSpec<4, 2, 4> for DoubleIntegrator {
    const KIND: &'static str = "double_integrator";
    const SUMMARY: &'static str = "the paper's planar double integrator (eq. 20): the output point of a feedback-linearized unicycle";
    const STATES: [Var; 4] = [
        Var::new("x1", "m"),
        Var::new("x2", "m/s"),
        Var::new("x3", "m"),
        Var::new("x4", "m/s"),
    ];
    const INPUTS: [Var; 2] = [Var::new("u1", "m/s^2"), Var::new("u2", "m/s^2")];
    const OUTPUTS: [Var; 4] = Self::STATES;
    const PARAMETERS: &'static [Parameter] = &[];
    const SETPOINT: &'static [Var] = &[Var::new("p_x", "m"), Var::new("p_y", "m")];
    const DISTURBED: &'static [usize] = &[1, 3];

    fn new(_: &[f64]) -> Result<Self, String> {
        Ok(DoubleIntegrator)
    }

    fn f<S: Scalar>(&self, x: &SVector<S, 4>, u: &SVector<S, 2>) -> SVector<S, 4> {
        SVector::from([x[1], u[0], x[3], u[1]])
    }

    fn output<S: Scalar>(&self, x: &SVector<S, 4>) -> SVector<S, 4> {
        *x
    }

    fn equilibrium(&self, r: &Vector2<f64>) -> SVector<f64, 4> {
        SVector::from([r[0], 0.0, r[1], 0.0])
    }

    fn point(&self, x: &SVector<f64, 4>) -> Vector4<f64> {
        Model::output_point(self, x)
    }
}

#[cfg(test)]
mod tests {
    use super::super::auto::{jacobians, seeded_jacobian, weighted_hessian};
    use super::super::test_support::{point, robot};
    use super::*;

    /// The automatic derivatives agree with the hand-written ones to 1e-10
    /// at a point away from every symmetry (both are exact: only round-off
    /// separates them).
    #[test]
    fn hand_written_derivatives_match_the_automatic_ones() {
        let m = robot();
        let (x, u, lambda) = point();
        let (f, fx, fu) = jacobians(&m, &x, &u);
        let (hf, hfx, hfu) = Model::f_and_jacobians(&m, &x, &u);
        assert!((f - hf).amax() < 1e-12);
        assert!((fx - hfx).amax() < 1e-10, "f_x: {fx} vs {hfx}");
        assert!((fu - hfu).amax() < 1e-10, "f_u: {fu} vs {hfu}");
        let auto = weighted_hessian(&m, &x, &u, &lambda);
        let hand = Model::weighted_hessian(&m, &x, &u, &lambda);
        assert!(
            (auto.xx - hand.xx).amax() < 1e-10,
            "{} vs {}",
            auto.xx,
            hand.xx
        );
        assert!((auto.ux - hand.ux).amax() < 1e-10);
        assert!((auto.uu - hand.uu).amax() < 1e-10);
        // The output map and its Jacobian, against the unicycle's own.
        let (y, jy) = seeded_jacobian(|s| ModelSpec::output(&m, &s), &x);
        assert!((y - m.output(&x)).amax() < 1e-12);
        assert!((jy - m.output_jacobian(&x)).amax() < 1e-10);
        // The double integrator: A and B, no curvature.
        let d = DoubleIntegrator;
        let x4 = SVector::from([0.3, -1.2, 0.7, 1.5]);
        let l4 = SVector::from([0.5, -1.1, 0.2, 0.8]);
        let (_, a, b) = jacobians(&d, &x4, &u);
        assert_eq!(a, crate::model::LinearModel::a(&d));
        assert_eq!(b, crate::model::LinearModel::b(&d));
        let h = weighted_hessian(&d, &x4, &u, &l4);
        assert_eq!(h, super::super::SecondOrder::zeros());
    }
}
