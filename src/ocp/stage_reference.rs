//! The reference per stage: y_ref at each stage's time, for a set point that
//! moves over the horizon (a trajectory), so that a plan previews it rather
//! than chasing the value at its start.
//!
//! The solver works relative to one rest state, the plan's x_ref,0 (its
//! dynamics, bounds and constraints are retargeted to it once a plan). Each
//! stage's cost is then the plan's cost moved by δᵢ = x_ref,i − x_ref,0, the
//! gap between the stage's rest state and the plan's: ℓᵢ(x̃, u) =
//! ℓ(x̃ − δᵢ, u), φ(x̃) = φ(x̃ − δ_N). For a cost on x − x_ref (the paper's)
//! this is exactly the cost on x − x_ref,i. For a cost on an output map
//! y(x) − y(x_ref) it is exactly y(x) − y(x_ref,i) when the rest states of
//! different set points differ by a shift that shifts y by as much, as in
//! every built-in model (their set point is a position, and so is y);
//! likewise the equilibrium input is the plan's.
//!
//! A waypoint schedule does not move within a plan: its δᵢ are not set, and
//! the costs are evaluated exactly as without this table.

use nalgebra::SVector;

/// δᵢ for i = 0 … N, when the set point moves within the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct StageReference<const NX: usize> {
    shift: Vec<SVector<f64, NX>>,
    moving: bool,
}

impl<const NX: usize> StageReference<NX> {
    /// Room for N + 1 stages, not moving; the only allocation.
    pub fn new(steps: usize) -> Self {
        Self {
            shift: vec![SVector::zeros(); steps + 1],
            moving: false,
        }
    }

    /// A set point held over the horizon: every δᵢ = 0.
    pub fn hold(&mut self) {
        self.moving = false;
    }

    /// δᵢ = `rest(i)` − `rest(0)` for each stage, from the stages' rest
    /// states (no allocation).
    pub fn moving(&mut self, mut rest: impl FnMut(usize) -> SVector<f64, NX>) {
        let origin = rest(0);
        for (i, d) in self.shift.iter_mut().enumerate() {
            *d = rest(i) - origin;
        }
        self.moving = true;
    }

    /// True when the set point moves within the plan.
    pub fn is_moving(&self) -> bool {
        self.moving
    }

    /// δᵢ, when the set point moves (else None: δᵢ = 0).
    pub fn shift(&self, i: usize) -> Option<&SVector<f64, NX>> {
        self.moving.then(|| &self.shift[i])
    }

    /// x̃ − δᵢ: the state relative to stage `i`'s rest state.
    pub fn relative(&self, i: usize, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        match self.shift(i) {
            Some(d) => x - d,
            None => *x,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_stage_is_relative_to_its_own_rest_state() {
        let mut r = StageReference::<2>::new(3);
        let x = SVector::from([1.0, 2.0]);
        assert_eq!(r.relative(2, &x), x);
        r.moving(|i| SVector::from([10.0 + i as f64, 5.0]));
        assert_eq!(r.shift(0), Some(&SVector::zeros()));
        assert_eq!(r.relative(3, &x), SVector::from([-2.0, 2.0]));
        r.hold();
        assert_eq!(r.relative(3, &x), x);
    }
}
