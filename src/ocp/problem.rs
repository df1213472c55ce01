//! Problem 1 of the paper on a grid of N steps.

use super::{Discretization, StageCost, TerminalCost};
use std::marker::PhantomData;

/// min Σᵢ ℓ(xᵢ, uᵢ) + φ(x_N) subject to x_{i+1} = F(xᵢ, uᵢ), x₀ given.
#[derive(Clone, Debug)]
pub struct Problem<D, const NX: usize, const NU: usize> {
    /// The dynamics on one grid step.
    pub dynamics: D,
    /// ℓ, the cost of one grid step.
    pub stage: StageCost<NX, NU>,
    /// φ, the terminal cost.
    pub terminal: TerminalCost<NX>,
    /// N, the number of grid steps in the horizon.
    pub steps: usize,
    _dims: PhantomData<([(); NX], [(); NU])>,
}

impl<D: Discretization<NX, NU>, const NX: usize, const NU: usize> Problem<D, NX, NU> {
    /// A problem over `steps` grid steps of `dynamics`.
    pub fn new(
        dynamics: D,
        stage: StageCost<NX, NU>,
        terminal: TerminalCost<NX>,
        steps: usize,
    ) -> Self {
        Self {
            dynamics,
            stage,
            terminal,
            steps,
            _dims: PhantomData,
        }
    }

    /// The horizon T = NΔ in seconds.
    pub fn horizon(&self) -> f64 {
        self.steps as f64 * self.dynamics.dt()
    }
}
