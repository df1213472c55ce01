//! The constraints on the plans, declared once for every model: the input
//! bounds U and the state bounds, in the model's own inputs and states, and
//! the weights of the path and terminal constraints the model declares.
//! `[control]` writes them (`input_min`, `input_max`, `state_min`,
//! `state_max`, `state_weight`, `state_margin`, `constraint_weight`,
//! `terminal_constraint_weight`); the builder turns them into the OCP's
//! constraints for whichever model the config names.

/// What the plans are constrained by. Each side is `None` when unbounded.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Constraints {
    /// `control.input_min` and `control.input_max`: NU numbers each.
    pub input: Option<InputBoundsSpec>,
    /// `control.state_min`, `state_max`, `state_weight`, `state_margin`:
    /// NX numbers each.
    pub state: Option<StateBoundsSpec>,
    /// `control.constraint_weight`: the L1 weight of each path constraint
    /// the model declares (∞: hard), empty for a model that declares none.
    pub path_weight: Vec<f64>,
    /// `control.terminal_constraint_weight`, the same for the terminal ones.
    pub terminal_weight: Vec<f64>,
}

/// U = {u : lo ≤ u ≤ hi}, one number per input, lo < hi. Whether U holds
/// the set point's input is for the model's equilibrium to say, when the
/// controller is built.
#[derive(Clone, Debug, PartialEq)]
pub struct InputBoundsSpec {
    /// `control.input_min`.
    pub lo: Vec<f64>,
    /// `control.input_max`.
    pub hi: Vec<f64>,
}

/// The state bounds: one number per state each, ±∞ for a free side, a
/// weight of ∞ for a hard bound.
#[derive(Clone, Debug, PartialEq)]
pub struct StateBoundsSpec {
    /// `control.state_min` (−∞ where not given).
    pub lo: Vec<f64>,
    /// `control.state_max` (∞ where not given).
    pub hi: Vec<f64>,
    /// `control.state_weight` (∞ where not given: hard).
    pub weight: Vec<f64>,
    /// `control.state_margin` (0 where not given): the plans keep to
    /// [lo + margin, hi − margin].
    pub margin: Vec<f64>,
}
