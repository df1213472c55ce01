//! The errors of the control problem's sections: plant, model, bounds,
//! reference, disturbance, grid and strategy.

use super::*;

#[test]
fn plant_errors() {
    refused(
        edited("kind = \"double_integrator\"", "kind = \"boat\""),
        &["plant.kind = \"boat\"", "unknown plant", "unicycle"],
    );
    refused(
        edited(
            "initial_state = [6.0, 2.0, 5.0, -4.0]",
            "initial_state = [6.0, 2.0]",
        ),
        &["plant.initial_state = [6.0, 2.0]", "4 finite numbers"],
    );
    refused(
        edited("[plant]", "[plant]\nsubsteps = 0"),
        &["plant.substeps = 0", "between 1 and 1000"],
    );
    // A unicycle key on the double integrator is not a key of that kind.
    refused(
        edited("[plant]", "[plant]\nmass = 4.0"),
        &["unknown field `mass`", "plant"],
    );
    let unicycle = "kind = \"unicycle\"\nmass = 4.0\ninertia = 0.08\nla = 0.25\ntheta0 = 0.0";
    assert!(edited("kind = \"double_integrator\"", unicycle).is_ok());
    refused(
        edited(
            "kind = \"double_integrator\"",
            &unicycle.replace("mass = 4.0", "mass = -4.0"),
        ),
        &["plant.mass = -4", "between 0.000001 and 1000000 kg"],
    );
    refused(
        edited(
            "kind = \"double_integrator\"",
            &unicycle.replace("la = 0.25\n", ""),
        ),
        &["missing field `la`"],
    );
}

#[test]
fn model_errors() {
    refused(
        with("[model]\nkind = \"airplane\""),
        &["model.kind = \"airplane\"", "unknown model"],
    );
    refused(
        with("[model]\nkind = \"unicycle\""),
        &[
            "model.kind = \"unicycle\"",
            "needs plant.kind = \"unicycle\"",
        ],
    );
}

#[test]
fn bounds_errors() {
    refused(
        edited("[control]", "[control]\ninput_min = [-1.0, -1.0]"),
        &[
            "control.input_max = (missing)",
            "required with control.input_min",
        ],
    );
    refused(
        edited(
            "[control]",
            "[control]\ninput_min = [-1.0, -1.0]\ninput_max = [1.0, -2.0]",
        ),
        &["control.input_max = [1.0, -2.0]", "must exceed"],
    );
    // A U without the set point's input u = 0 is valid as written, and
    // refused when the controller is built, before anything runs.
    let no_rest = edited(
        "[control]",
        "[control]\ninput_min = [0.5, -1.0]\ninput_max = [1.0, 1.0]",
    )
    .unwrap();
    let e = crate::assemble::check(&no_rest).unwrap_err().to_string();
    assert!(
        e.starts_with("control.input_min = [0.5, -1.0]: U must contain the set point's equilibrium input [0.0, 0.0]"),
        "{e}"
    );
    refused(
        edited(
            "[control]",
            "[control]\ninput_min = [-1.0]\ninput_max = [1.0, 1.0]",
        ),
        &["control.input_min = [-1.0]", "2 finite numbers"],
    );
}

#[test]
fn reference_errors() {
    refused(
        with("[reference]\nwaypoints = [[1.0, 2.0], [3.0, 4.0]]"),
        &[
            "reference.dwell = (missing)",
            "required with two or more reference.waypoints",
        ],
    );
    refused(
        with("[reference]\nwaypoints = [[1.0, 2.0], [3.0]]\ndwell = 1.0"),
        &["reference.waypoints[1] = [3.0]", "2 finite numbers"],
    );
    refused(
        with("[reference]\ndwell = 1.0"),
        &["reference.dwell = 1", "needs reference.waypoints"],
    );
    refused(
        with("[reference]\nwaypoints = [[1.0, 2.0]]\ndwell = 0.0"),
        &["reference.dwell = 0", "positive"],
    );
}

#[test]
fn disturbance_errors() {
    refused(
        with("[disturbance]\nkind = \"hurricane\""),
        &["disturbance.kind = \"hurricane\"", "unknown disturbance"],
    );
    // A key of another kind is an unknown key of this one.
    refused(
        with("[disturbance]\nkind = \"paper\"\nstd = 1.0"),
        &["unknown field `std`", "disturbance"],
    );
    refused(
        with("[disturbance]\nkind = \"gust\"\nhold = 0.2"),
        &["missing field `std`"],
    );
    refused(
        with("[disturbance]\nkind = \"gust\"\nstd = -1.0\nhold = 0.2"),
        &["disturbance.std = -1", "between 0 and 1000000 m/s^2"],
    );
    refused(
        with("[disturbance]\nkind = \"sine\"\namplitude = 1.0\nfrequency = 0.0"),
        &["disturbance.frequency = 0", "positive"],
    );
    refused(
        with("[disturbance]\nkind = \"constant\"\naccel = [1.0]"),
        &["disturbance.accel = [1.0]", "2 finite numbers"],
    );
    let cfg = with("[disturbance]\nkind = \"paper\"").unwrap();
    assert_eq!(
        cfg.disturbance,
        Disturbance::Paper {
            amplitude: keys::disturbance::AMPLITUDE.value()
        }
    );
}

#[test]
fn grid_and_strategy_errors() {
    refused(
        edited("sampling_period = 0.5", "sampling_period = 0.52"),
        &["control.sampling_period = 0.52", "multiple of ocp.step"],
    );
    refused(
        edited("[control]", "[control]\ntick = 0.003"),
        &["ocp.step = 0.05", "multiple of control.tick"],
    );
    refused(
        edited("strategy = \"modified\"", "strategy = \"fast\""),
        &["control.strategy = \"fast\"", "unknown strategy"],
    );
}

/// A kind without keys of its own refuses the keys of the others like any
/// unknown key, rather than ignoring them.
#[test]
fn a_kind_without_keys_refuses_any_key_beside_it() {
    refused(
        with("[disturbance]\nkind = \"none\"\nstd = 1.0"),
        &["unknown field `std`", "disturbance"],
    );
    refused(
        edited("kind = \"care\"", "kind = \"care\"\nkappa = 0.5"),
        &["unknown field `kappa`", "ocp.terminal"],
    );
    refused(
        with("[model]\nkind = \"double_integrator\"\nmass = 4.0"),
        &["unknown field `mass`", "model"],
    );
}

/// A misspelt key or kind is answered with the one meant, when one is
/// close; a key like none of them is not.
#[test]
fn a_misspelt_key_or_kind_suggests_the_one_meant() {
    assert_eq!(
        edited("horizon = 5.0", "horizn = 5.0")
            .unwrap_err()
            .to_string(),
        "test.toml:7:1: ocp.horizn: unknown field `horizn`, expected one of `horizon`, `step`, `q`, `r`, `terminal`; did you mean `horizon`?"
    );
    refused(
        edited(
            "sampling_period = 0.5",
            "sampling_period = 0.5\nsampling_perod = 0.5",
        ),
        &[
            "unknown field `sampling_perod`",
            "did you mean `sampling_period`?",
        ],
    );
    refused(
        edited("kind = \"double_integrator\"", "kind = \"unicylce\""),
        &[
            "plant.kind = \"unicylce\"",
            "unknown plant",
            "did you mean unicycle?)",
        ],
    );
    let far = edited("horizon = 5.0", "horizon = 5.0\ncolour = 1")
        .unwrap_err()
        .to_string();
    assert!(!far.contains("did you mean"), "{far}");
}
