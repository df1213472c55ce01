//! State bounds (`control.state_min`, `state_max`,
//! `state_weight`, `state_margin`): sized by the model's states, every fault
//! named, the paper's models' as every other's.

use super::named::{cartpole_edited, cartpole_with};
use super::*;

/// The state bounds of `cfg`.
fn state(cfg: Config) -> Option<StateBoundsSpec> {
    cfg.constraints.state
}

/// `control.state_min`, `state_max` and `state_weight`: one number per state
/// each, ±∞ for a free side, validated into the spec; every fault named.
#[test]
fn state_bounds_are_one_number_per_state_and_name_the_state_at_fault() {
    let bounded = |extra: &str| {
        cartpole_edited(
            "input_max = [80.0]",
            &format!("input_max = [80.0]\n{extra}"),
        )
    };
    let cfg =
        bounded("state_min = [-0.5, -inf, -inf, -inf]\nstate_max = [0.5, inf, inf, inf]").unwrap();
    let sb = state(cfg).unwrap();
    assert_eq!(
        sb.lo,
        [
            -0.5,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY
        ]
    );
    assert_eq!(sb.hi, [0.5, f64::INFINITY, f64::INFINITY, f64::INFINITY]);
    assert_eq!(sb.weight, [f64::INFINITY; 4], "hard unless weighted");
    // One side alone leaves the other free.
    let sb = state(bounded("state_max = [0.5, inf, inf, inf]").unwrap()).unwrap();
    assert_eq!(sb.lo, [f64::NEG_INFINITY; 4]);
    let sb = state(
        bounded("state_max = [0.5, inf, inf, inf]\nstate_weight = [100.0, inf, inf, inf]").unwrap(),
    )
    .unwrap();
    assert_eq!(sb.weight[0], 100.0);
    assert_eq!(state(cartpole_with("").unwrap()), None);
    refused(
        bounded("state_max = [0.5, inf]"),
        &[
            "control.state_max = [0.5, inf]",
            "expected 4 numbers (p, theta, v, omega)",
        ],
    );
    refused(
        bounded("state_min = [nan, -inf, -inf, -inf]"),
        &[
            "control.state_min = [NaN",
            "p's entry is NaN, which bounds nothing",
        ],
    );
    refused(
        bounded("state_max = [0.5, inf, inf, inf]\nstate_weight = [1.0, inf]"),
        &[
            "control.state_weight = [1.0, inf]",
            "expected 4 numbers",
            "a positive weight each",
        ],
    );
    refused(
        bounded("state_max = [0.5, inf, inf, inf]\nstate_weight = [1.0, 2.0, inf, inf]"),
        &["control.state_weight", "weighs theta, which has no bound"],
    );
    refused(
        bounded("state_min = [0.5, -inf, -inf, -inf]\nstate_max = [0.5, inf, inf, inf]"),
        &[
            "control.state_max = [0.5, inf, inf, inf]",
            "leaves no room for p",
        ],
    );
    refused(
        bounded("state_min = [-inf, inf, -inf, -inf]"),
        &["control.state_min", "leaves no room for theta"],
    );
    refused(
        bounded("state_max = [0.5, inf, inf, inf]\nstate_weight = [0.0, inf, inf, inf]"),
        &[
            "control.state_weight = [0.0, inf, inf, inf]",
            "p's weight must be positive",
        ],
    );
    refused(
        bounded("state_weight = [1.0, 1.0, 1.0, 1.0]"),
        &["control.state_weight", "none are given"],
    );
    refused(
        bounded("state_margin = [0.1, 0.0, 0.0, 0.0]"),
        &[
            "control.state_margin",
            "keeps inside state bounds, and none are given",
        ],
    );
    let sb = state(
        bounded("state_max = [0.5, inf, inf, inf]\nstate_margin = [0.05, 0.0, 0.0, 0.0]").unwrap(),
    )
    .unwrap();
    assert_eq!(sb.margin, [0.05, 0.0, 0.0, 0.0]);
    assert_eq!(
        state(bounded("state_max = [0.5, inf, inf, inf]").unwrap())
            .unwrap()
            .margin,
        [0.0; 4],
        "no margin unless given"
    );
    refused(
        bounded(
            "state_min = [-0.5, -inf, -inf, -inf]\nstate_max = [0.5, inf, inf, inf]\nstate_margin = [0.5, 0.0, 0.0, 0.0]",
        ),
        &[
            "control.state_margin = [0.5, 0.0, 0.0, 0.0]",
            "p's margin must be finite, ≥ 0 and leave room between its bounds (-0.5 to 0.5)",
        ],
    );
    refused(
        bounded("state_max = [0.5, inf, inf, inf]\nstate_margin = [-0.1, 0.0, 0.0, 0.0]"),
        &["control.state_margin", "p's margin must be finite, ≥ 0"],
    );
}

/// The paper's models take state bounds as every model does, one per state
/// of the model the controller plans on: the double integrator's x1..x4,
/// the unicycle's x, y, theta, v, omega.
#[test]
fn the_paper_models_take_state_bounds_in_their_own_states() {
    let cfg = edited(
        "[control]",
        "[control]\nstate_min = [-inf, -inf, -0.5, -inf]\nstate_max = [inf, inf, 0.5, inf]",
    )
    .unwrap();
    let sb = state(cfg).unwrap();
    assert_eq!(
        (sb.lo[2], sb.hi[2], sb.weight[2]),
        (-0.5, 0.5, f64::INFINITY)
    );
    refused(
        edited("[control]", "[control]\nstate_max = [1.0, 1.0]"),
        &[
            "control.state_max = [1.0, 1.0]",
            "expected 4 numbers (x1, x2, x3, x4)",
        ],
    );
}
