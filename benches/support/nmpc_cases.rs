//! The nonlinear planner's peer cases (made by scripts/peer_nmpc.sh) as rhcd
//! configs. Unicycle cases (tests/data/peer_nmpc.json: the eight named
//! ones; peer_nmpc_random.json: drawn at random) run
//! config/unicycle-nonlinear.toml, or -constrained.toml for a bounded case,
//! from the case's initial state on a grid of its N. Cart-pole cases
//! (peer_nmpc_cartpole.json) run the acados example's OCP (N = 40,
//! Δ = 0.02, Q = P = diag(1e3, 1e3, 1e-2, 1e-2), R = 1e-2, |F| ≤ 80) from
//! the case's state. The constrained cases: the same cart-pole with its cart
//! held to |p| ≤ p_max (peer_nmpc_rail.json), and
//! config/kinematic_unicycle.toml's OCP from the case's state with a wall
//! on y (peer_nmpc_corridor.json), both on the states x₁ … x_N.

#![allow(dead_code)]

use rhcd::config::{
    Config, InputBoundsSpec, ModelKind, NamedSpec, NamedTerminal, PlantKind, StateBoundsSpec,
    raw::Overrides,
};
use std::path::Path;

/// One stored case.
pub struct Case {
    /// Its name in the JSON.
    pub name: String,
    /// The peers' best cost.
    pub best_cost: f64,
    /// The peers' best u*₀.
    pub best_u0: Vec<f64>,
    /// rhcd's config for it.
    pub config: Config,
}

impl Case {
    /// Whether a cart-pole case's pole starts within half a turn of upright
    /// (|θ₀| ≤ π). There the peers' OCP, which weighs θ − 0 as written, is
    /// rhcd's, which takes θ₀ to the upright nearest it; from beyond, the
    /// peers swing the pole back to θ = 0 and rhcd on to 2π: another
    /// problem, with another optimum.
    pub fn pole_within_half_a_turn_of_upright(&self) -> bool {
        match &self.config.model {
            rhcd::config::ModelKind::Named(ns) => ns.initial_state[1].abs() <= std::f64::consts::PI,
            _ => true,
        }
    }
}

/// The eight named unicycle cases.
pub fn cases() -> Vec<Case> {
    load("tests/data/peer_nmpc.json", unicycle)
}

/// The unicycle cases drawn at random.
pub fn random_cases() -> Vec<Case> {
    load("tests/data/peer_nmpc_random.json", unicycle)
}

/// The cart-pole cases.
pub fn cartpole_cases() -> Vec<Case> {
    load("tests/data/peer_nmpc_cartpole.json", cartpole)
}

/// The cart-pole on a rail.
pub fn rail_cases() -> Vec<Case> {
    load("tests/data/peer_nmpc_rail.json", rail)
}

/// The kinematic unicycle in a corridor.
pub fn corridor_cases() -> Vec<Case> {
    load("tests/data/peer_nmpc_corridor.json", corridor)
}

fn number(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap()
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(number).collect()
}

fn load(file: &str, config: fn(&serde_json::Value) -> Config) -> Vec<Case> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join(file)).unwrap();
    let data: serde_json::Value = serde_json::from_str(&text).unwrap();
    data["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|case| Case {
            name: case["name"].as_str().unwrap().to_string(),
            best_cost: number(&case["best_cost"]),
            best_u0: numbers(&case["best_u0"]),
            config: config(case),
        })
        .collect()
}

/// A unicycle case's config.
fn unicycle(case: &serde_json::Value) -> Config {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = if case["bounded"].as_bool().unwrap() {
        "config/unicycle-constrained.toml"
    } else {
        "config/unicycle-nonlinear.toml"
    };
    let p = numbers(&case["initial_output"]);
    let n = case["steps"].as_u64().unwrap();
    let text = std::fs::read_to_string(root.join(file)).unwrap();
    let edits = [
        ("step = 0.05", format!("step = {}", 5.0 / n as f64)),
        (
            "initial_state = [6.0, 2.0, 5.0, -4.0]",
            format!("initial_state = {p:?}"),
        ),
        (
            "theta0 = -1.1071487177940904",
            format!("theta0 = {}", number(&case["theta0"])),
        ),
    ];
    let mut edited = text.clone();
    for (from, to) in &edits {
        assert!(text.contains(from), "{file} has no {from:?}");
        edited = edited.replace(from, to);
    }
    Config::parse(&edited, file, &Overrides::default()).unwrap()
}

/// A cart-pole case's config: the grid and loop from a minimal file, the
/// named model's part set directly.
fn cartpole(case: &serde_json::Value) -> Config {
    let n = case["steps"].as_u64().unwrap();
    let text = format!(
        "[plant]\nkind = \"double_integrator\"\ninitial_state = [0.0, 0.0, 0.0, 0.0]\n\
         [ocp]\nhorizon = {}\nstep = 0.02\nq = [1.0, 1.0, 1.0, 1.0]\nr = [1.0, 1.0]\n\
         [ocp.terminal]\nkind = \"care\"\n[control]\nstrategy = \"modified\"\n\
         sampling_period = 0.02\ntick = 0.001\n[simulation]\nduration = 2.0\n",
        0.02 * n as f64
    );
    let mut cfg = Config::parse(&text, "cartpole", &Overrides::default()).unwrap();
    let q =
        nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1e3, 1e3, 1e-2, 1e-2]));
    let params = vec![1.0, 0.1, 0.8, 9.81];
    cfg.model = ModelKind::Named(Box::new(NamedSpec {
        info: rhcd::model::registry::lookup("cartpole").unwrap(),
        model: params.clone(),
        plant: params,
        initial_state: numbers(&case["initial_state"]),
        q: q.clone(),
        r: nalgebra::DMatrix::from_element(1, 1, 1e-2),
        terminal: NamedTerminal::Matrix(q),
    }));
    cfg.constraints.input = Some(InputBoundsSpec {
        lo: vec![-80.0],
        hi: vec![80.0],
    });
    cfg.plant.kind = PlantKind::Named;
    cfg
}

/// A rail case's config: the cart-pole's, the cart held to |p| ≤ p_max.
fn rail(case: &serde_json::Value) -> Config {
    let mut cfg = cartpole(case);
    let p_max = number(&case["p_max"]);
    let inf = f64::INFINITY;
    cfg.constraints.state = Some(StateBoundsSpec {
        lo: vec![-p_max, -inf, -inf, -inf],
        hi: vec![p_max, inf, inf, inf],
        weight: vec![inf; 4],
        margin: vec![0.0; 4],
    });
    cfg
}

/// A corridor case's config: config/kinematic_unicycle.toml from the case's
/// state, its walls as `control.state_min` and `state_max` on y, and its
/// first waypoint alone (the peers' set point; the second lies beyond some
/// of the walls).
fn corridor(case: &serde_json::Value) -> Config {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = "config/kinematic_unicycle.toml";
    let text = std::fs::read_to_string(root.join(file)).unwrap();
    let wall = |key: &str, none: &str| match case[key].as_f64() {
        Some(v) => format!("{v:?}"),
        None => none.to_string(),
    };
    let edits = [
        (
            "waypoints = [[1.0, 1.0], [-1.0, 0.5]]",
            "waypoints = [[1.0, 1.0]]".to_string(),
        ),
        (
            "initial_state = [-2.0, 1.0, 0.5]",
            format!("initial_state = {:?}", numbers(&case["initial_state"])),
        ),
        (
            "input_max = [1.0, 2.0]",
            format!(
                "input_max = [1.0, 2.0]\nstate_min = [-inf, {}, -inf]\nstate_max = [inf, {}, inf]",
                wall("y_min", "-inf"),
                wall("y_max", "inf")
            ),
        ),
    ];
    let mut edited = text.clone();
    for (from, to) in &edits {
        assert!(text.contains(from), "{file} has no {from:?}");
        edited = edited.replace(from, to);
    }
    Config::parse(&edited, file, &Overrides::default()).unwrap()
}
