//! Models known by name: `[model]` and `[plant]` of a kind the registry
//! knows, every list sized and every error worded by the model's
//! description, and a kind a program registers accepted like a built-in one.

use super::super::shipped;
use super::*;
use nalgebra::{DMatrix, Vector2, Vector4};

/// config/cartpole.toml.
fn cartpole() -> &'static str {
    shipped::get("cartpole").unwrap().text
}

/// config/cartpole.toml with `from` replaced by `to`.
pub(super) fn cartpole_edited(from: &str, to: &str) -> Result<Config, ConfigError> {
    assert!(cartpole().contains(from), "{from:?}");
    parse(&cartpole().replacen(from, to, 1))
}

/// config/cartpole.toml with `extra` appended.
pub(super) fn cartpole_with(extra: &str) -> Result<Config, ConfigError> {
    parse(&format!("{}\n{extra}", cartpole()))
}

/// The named model's spec of a validated config.
pub(super) fn spec(cfg: Config) -> NamedSpec {
    match cfg.model {
        ModelKind::Named(spec) => *spec,
        other => panic!("not a named model: {other:?}"),
    }
}

#[test]
fn the_cartpole_file_validates_to_its_spec() {
    let cfg = parse(cartpole()).unwrap();
    assert_eq!(
        cfg.plant,
        PlantSpec {
            kind: PlantKind::Named,
            initial_state: Vector4::zeros(),
            substeps: 1,
            external: false,
            state_rate: None,
        }
    );
    assert_eq!((cfg.grid.steps, cfg.grid.ticks_per_interval), (40, 20));
    assert_eq!(cfg.simulation.duration_ticks, 2000);
    let input = Some(InputBoundsSpec {
        lo: vec![-80.0],
        hi: vec![80.0],
    });
    assert_eq!(cfg.constraints.input, input);
    let s = spec(cfg);
    assert_eq!(s.info.kind(), "cartpole");
    assert_eq!(s.model, [1.0, 0.1, 0.8, 9.81]);
    assert_eq!(s.plant, s.model);
    assert_eq!(s.initial_state, [0.0, std::f64::consts::PI, 0.0, 0.0]);
    let weights = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1e3, 1e3, 1e-2, 1e-2]));
    assert_eq!(s.q, weights);
    assert_eq!(s.r, DMatrix::from_element(1, 1, 1e-2));
    assert_eq!(s.terminal, NamedTerminal::Matrix(weights));
}

#[test]
fn the_kinematic_unicycle_file_validates_to_its_spec() {
    let cfg = shipped::get("kinematic_unicycle")
        .unwrap()
        .load(&raw::Overrides::default())
        .unwrap();
    assert_eq!(
        cfg.reference.waypoints(),
        [Vector2::new(1.0, 1.0), Vector2::new(-1.0, 0.5)]
    );
    let input = Some(InputBoundsSpec {
        lo: vec![-1.0, -2.0],
        hi: vec![1.0, 2.0],
    });
    assert_eq!(cfg.constraints.input, input);
    let s = spec(cfg);
    assert_eq!(
        (s.model.as_slice(), s.plant.as_slice()),
        (&[0.25, 1.0][..], &[0.25, 1.0][..])
    );
    assert_eq!(s.initial_state, [-2.0, 1.0, 0.5]);
    assert_eq!(s.r, DMatrix::from_diagonal_element(2, 2, 0.1));
    assert_eq!(
        s.terminal,
        NamedTerminal::Matrix(DMatrix::from_diagonal_element(2, 2, 5.0))
    );
}

#[test]
fn plant_parameters_default_to_the_models_and_may_differ() {
    let s = spec(cartpole_edited("[plant]", "cart_mass = 2.0\nlength = 1\n[plant]").unwrap());
    assert_eq!(
        (s.model.clone(), s.plant),
        (vec![2.0, 0.1, 1.0, 9.81], vec![2.0, 0.1, 1.0, 9.81])
    );
    let s = spec(cartpole_edited("# cart_mass = 1.1", "cart_mass = 1.1\npole_mass = 0.2").unwrap());
    assert_eq!(s.model, [1.0, 0.1, 0.8, 9.81]);
    assert_eq!(s.plant, [1.1, 0.2, 0.8, 9.81]);
    // A value outside its declared range is named by its key, with the
    // range and what it is.
    refused(
        cartpole_edited("[plant]", "length = -0.8\n[plant]"),
        &[
            "model.length = -0.8",
            "must be between 0.01 and 100 m",
            "length l of the pole",
        ],
    );
    refused(
        cartpole_edited("# cart_mass = 1.1", "cart_mass = 0"),
        &["plant.cart_mass = 0", "must be between 0.01 and 1000 kg"],
    );
    refused(
        cartpole_edited("[plant]", "gravity = inf\n[plant]"),
        &["model.gravity = inf", "must be finite"],
    );
    refused(
        cartpole_edited("[plant]", "gravity = \"g\"\n[plant]"),
        &["model", "`gravity`", "invalid type"],
    );
}

#[test]
fn every_list_has_the_models_size_and_names_its_entries() {
    let x0 = "initial_state = [0.0, 3.141592653589793, 0.0, 0.0]";
    refused(
        cartpole_edited(x0, "initial_state = [0.0, 3.0, 0.0]"),
        &[
            "plant.initial_state = [0.0, 3.0, 0.0]",
            "expected 4 finite numbers (p, theta, v, omega)",
        ],
    );
    refused(
        cartpole_edited("q = [1e3, 1e3, 1e-2, 1e-2]", "q = [1.0, 1.0, 1.0]"),
        &[
            "ocp.q = [1.0, 1.0, 1.0]",
            "expected 4 numbers",
            "on p, theta, v, omega",
        ],
    );
    refused(
        cartpole_edited("r = [1e-2]", "r = [1.0, 1.0]"),
        &[
            "ocp.r = [1.0, 1.0]",
            "expected 1 number (or 1 row of 1), on F",
        ],
    );
    refused(
        cartpole_edited("p = [1e3, 1e3, 1e-2, 1e-2]", "p = [1.0, 1.0]"),
        &["ocp.terminal.p = [1.0, 1.0]", "expected 4 numbers"],
    );
    refused(
        cartpole_edited("input_min = [-80.0]", "input_min = [-80.0, -1.0]"),
        &[
            "control.input_min = [-80.0, -1.0]",
            "expected 1 finite number (F)",
        ],
    );
    refused(
        cartpole_edited("input_max = [80.0]", "input_max = [-90.0]"),
        &[
            "control.input_max = [-90.0]",
            "must exceed control.input_min",
        ],
    );
    refused(
        cartpole_edited("input_max = [80.0]", ""),
        &["control.input_max", "required with control.input_min"],
    );
    refused(
        cartpole_with("[reference]\nwaypoints = [[0.5, 0.0]]"),
        &[
            "reference.waypoints[0] = [0.5, 0.0]",
            "expected 1 finite number (p)",
        ],
    );
    // A set point of one coordinate is held as (p, 0).
    let cfg = cartpole_with("[reference]\nwaypoints = [[0.5], [-0.5]]\ndwell = 1.0").unwrap();
    assert_eq!(
        cfg.reference.waypoints(),
        [Vector2::new(0.5, 0.0), Vector2::new(-0.5, 0.0)]
    );
}

#[test]
fn a_named_models_weights_are_checked_for_what_they_weigh() {
    // Q may leave outputs unweighted; R may not.
    assert!(cartpole_edited("q = [1e3, 1e3, 1e-2, 1e-2]", "q = [1.0, 1.0, 0.0, 0.0]").is_ok());
    refused(
        cartpole_edited("q = [1e3, 1e3, 1e-2, 1e-2]", "q = [1.0, 1.0, -1.0, 0.0]"),
        &[
            "ocp.q = [1.0, 1.0, -1.0, 0.0]",
            "symmetric positive semi-definite",
        ],
    );
    refused(
        cartpole_edited("r = [1e-2]", "r = [0.0]"),
        &["ocp.r = [0.0]", "symmetric positive-definite"],
    );
    refused(
        cartpole_edited(
            "p = [1e3, 1e3, 1e-2, 1e-2]",
            "p = [[1, 2, 0, 0], [2, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
        ),
        &["ocp.terminal.p", "symmetric positive semi-definite"],
    );
    // The cart-pole's linearization is stabilizable: P may be designed.
    let designed = |kind: &str| {
        let t = cartpole().replacen("kind = \"matrix\"\np = [1e3, 1e3, 1e-2, 1e-2]", kind, 1);
        spec(parse(&t).unwrap()).terminal
    };
    assert_eq!(designed("kind = \"lqr\""), NamedTerminal::Lqr);
    assert_eq!(designed("kind = \"care\""), NamedTerminal::Lqr);
    assert_eq!(
        designed("kind = \"chen_allgower\"\nkappa = 0.1"),
        NamedTerminal::ChenAllgower { kappa: 0.1 }
    );
}

#[test]
fn a_model_with_its_own_law_needs_its_p_written() {
    let text = shipped::get("kinematic_unicycle").unwrap().text;
    let matrix = "kind = \"matrix\"               # its own terminal law steers it home: no LQR is designed for it\np = [5.0, 5.0]";
    assert!(text.contains(matrix));
    for (kind, name) in [
        ("kind = \"chen_allgower\"\nkappa = 0.1", "chen_allgower"),
        ("kind = \"lqr\"", "lqr"),
    ] {
        refused(
            parse(&text.replacen(matrix, kind, 1)),
            &[
                &format!("ocp.terminal.kind = \"{name}\""),
                "kinematic_unicycle brings its own terminal law",
                "kind = \"matrix\"",
            ],
        );
    }
}

#[test]
fn unknown_kinds_and_keys_are_refused_with_the_known_ones() {
    refused(
        cartpole_edited("kind = \"cartpole\"        # its", "kind = \"boat\"  # its"),
        &[
            "model.kind = \"boat\"",
            "unknown model",
            "double_integrator",
            "unicycle",
            "cartpole",
            "kinematic_unicycle",
        ],
    );
    refused(
        cartpole_edited("[plant]", "mass = 1.0\n[plant]"),
        &[
            "model",
            "unknown field `mass`",
            "expected one of `cart_mass`, `pole_mass`, `length`, `gravity`",
        ],
    );
    refused(
        cartpole_edited("# cart_mass = 1.1", "theta0 = 0.1"),
        &[
            "plant",
            "unknown field `theta0`",
            "`initial_state`, `substeps`, `state_rate`, `cart_mass`",
        ],
    );
    refused(
        cartpole_edited("initial_state = [0.0, 3.141592653589793, 0.0, 0.0]", ""),
        &["plant", "missing field `initial_state`"],
    );
    refused(
        cartpole_edited("# cart_mass = 1.1", "substeps = 0"),
        &["plant.substeps = 0", "between 1 and 1000"],
    );
}

#[test]
fn the_plant_is_the_models_kind() {
    let plant = "kind = \"cartpole\"        # the true";
    refused(
        cartpole_edited(plant, "kind = \"double_integrator\"  # the true"),
        &[
            "plant.kind = \"double_integrator\"",
            "model.kind = \"cartpole\" needs plant.kind = \"cartpole\"",
        ],
    );
    refused(
        cartpole_edited(plant, "kind = \"kinematic_unicycle\"  # the true"),
        &[
            "plant.kind = \"kinematic_unicycle\"",
            "needs plant.kind = \"cartpole\"",
        ],
    );
    refused(
        edited("kind = \"double_integrator\"", "kind = \"cartpole\""),
        &[
            "plant.kind = \"cartpole\"",
            "needs model.kind = \"cartpole\"",
        ],
    );
    // The paper's models keep their terminal kinds; a P as written is a named model's.
    assert_eq!(
        edited("kind = \"care\"", "kind = \"lqr\"")
            .unwrap()
            .ocp
            .terminal,
        TerminalKind::Care
    );
    refused(
        edited(
            "kind = \"care\"",
            "kind = \"matrix\"\np = [1.0, 1.0, 1.0, 1.0]",
        ),
        &["ocp.terminal.kind = \"matrix\"", "model known by name"],
    );
}

#[test]
fn an_external_robot_may_be_a_named_model() {
    let text = cartpole().replacen(
        "[plant]\n",
        "[plant]\nkind = \"external\"\n[plant.robot]\n",
        1,
    );
    let text = text.replacen("# cart_mass = 1.1", "cart_mass = 1.5", 1);
    let cfg = parse(&text).unwrap();
    assert!(cfg.plant.external && cfg.plant.kind == PlantKind::Named);
    assert_eq!(spec(cfg).plant, [1.5, 0.1, 0.8, 9.81]);
    refused(
        parse(&text.replacen(
            "kind = \"cartpole\"        # the",
            "kind = \"boat\" # the",
            1,
        )),
        &[
            "plant.robot.kind = \"boat\"",
            "unknown plant",
            "external",
            "cartpole",
        ],
    );
    refused(
        parse(&text.replacen("cart_mass = 1.5", "cart_mass = -1.5", 1)),
        &["plant.robot.cart_mass = -1.5"],
    );
    refused(
        parse(&text.replacen("[0.0, 3.141592653589793, 0.0, 0.0]", "[0.0]", 1)),
        &["plant.robot.initial_state = [0.0]", "(p, theta, v, omega)"],
    );
}

#[test]
fn the_safety_envelope_holds_a_named_models_initial_state() {
    // Its angle (the pole hanging at pi) is not in the envelope; its position is.
    assert!(cartpole_with("[safety]\nmax_state = 3.0").is_ok());
    let text = cartpole().replacen("[0.0, 3.141592653589793", "[3.5, 3.141592653589793", 1);
    refused(
        parse(&format!("{text}\n[safety]\nmax_state = 3.0")),
        &[
            "plant.initial_state = [3.5, 3.141592653589793, 0.0, 0.0]",
            "outside safety.max_state = 3",
        ],
    );
}

#[test]
fn the_raw_form_keeps_a_named_models_keys_dotted() {
    let raw = super::super::parse::parse(cartpole(), "cartpole.toml").unwrap();
    let value = toml::Value::try_from(&raw).unwrap();
    assert_eq!(value["model"]["kind"].as_str(), Some("cartpole"));
    // The model's parameters with their defaults; the plant's as written.
    assert_eq!(value["model"]["length"].as_float(), Some(0.8));
    assert_eq!(value["plant"]["substeps"].as_integer(), Some(1));
    assert!(value["plant"].get("length").is_none());
}
