//! The states that are angles: θ and θ + 2πk are the same pose, and every
//! difference the controller takes between two states (the NE correction's
//! δx, the terminal law's x − r, the OCP's x₀ against its set point, the
//! closed loop's cost) is taken between the equivalents nearest each other.
//!
//! The plant's own angle is left as it runs (a pole swung a full turn
//! reads 2π, a heading keeps counting turns): the controller maps it, never
//! the robot. Everything here is a copy on the stack, for the fast thread.

use nalgebra::SVector;
use std::f64::consts::{PI, TAU};

/// The indices of a model's states that are angles (rad), as its
/// description declares them (`ModelSpec::ANGLES`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Angles(pub &'static [usize]);

impl Angles {
    /// No state is an angle (the double integrator's point).
    pub const NONE: Angles = Angles(&[]);

    /// `x` with each angle moved by whole turns to within half a turn of
    /// `near`'s (the other components as they are): the equivalent of `x`
    /// on `near`'s branch. An angle already on it is left to the bit, so
    /// that a run that never leaves its branch is the run it was; one at
    /// exactly half a turn stays where it is (a pole hanging at π swings up
    /// as it did). A non-finite angle stays non-finite.
    pub fn nearest<const NX: usize>(
        &self,
        x: &SVector<f64, NX>,
        near: &SVector<f64, NX>,
    ) -> SVector<f64, NX> {
        let mut x = *x;
        for &i in self.0 {
            let d = x[i] - near[i];
            let w = wrap(d);
            if w != d {
                x[i] = near[i] + w;
            }
        }
        x
    }

    /// `x − of` with each angle's difference taken the short way round,
    /// in (−π, π].
    pub fn difference<const NX: usize>(
        &self,
        x: &SVector<f64, NX>,
        of: &SVector<f64, NX>,
    ) -> SVector<f64, NX> {
        let mut d = x - of;
        for &i in self.0 {
            d[i] = wrap(d[i]);
        }
        d
    }
}

/// `a` by whole turns into (−π, π]; unchanged, to the bit, when it is
/// there already.
pub fn wrap(a: f64) -> f64 {
    let turns = ((a - PI) / TAU).ceil();
    if turns == 0.0 { a } else { a - TAU * turns }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn an_angle_is_taken_on_the_branch_nearest_the_other() {
        let heading = Angles(&[2]);
        let near = Vector3::new(1.0, 2.0, 0.1);
        for turns in [-3.0, -1.0, 0.0, 1.0, 2.0, 100.0] {
            let x = Vector3::new(5.0, -4.0, 0.3 + turns * TAU);
            let on = heading.nearest(&x, &near);
            assert_eq!((on[0], on[1]), (5.0, -4.0), "only the angle moves");
            assert!((on[2] - 0.3).abs() < 1e-12, "{turns} turns: {}", on[2]);
            assert!((heading.difference(&x, &near)[2] - 0.2).abs() < 1e-12);
        }
        // Across the cut: 3.1 from −3.1 is 0.083 rad the short way, not 6.2.
        let d = heading.difference(&Vector3::new(0.0, 0.0, 3.1), &Vector3::new(0.0, 0.0, -3.1));
        assert!((d[2] - (6.2 - TAU)).abs() < 1e-12, "{d}");
        let far = Vector3::new(0.0, 0.0, 10.0 * TAU);
        assert_eq!(Angles::NONE.nearest(&far, &near), far);
        assert!(heading.nearest(&Vector3::new(0.0, 0.0, f64::NAN), &near)[2].is_nan());
        // Half a turn stays (the hanging pole), and on the branch nothing
        // moves by a bit.
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        let x = Vector3::new(0.0, 0.0, 0.1 + 1e-17);
        assert_eq!(heading.nearest(&x, &near), x);
        assert_eq!(heading.difference(&x, &near), x - near);
    }
}
