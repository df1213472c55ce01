//! The nonlinear planner's peer cases (tests/data/peer_nmpc.json, made by
//! scripts/peer_nmpc.sh) as rhcd configs: config/unicycle-nonlinear.toml, or
//! -constrained.toml for a bounded case, from the case's initial state on a
//! grid of its N.

use rhcd::config::{Config, raw::Overrides};
use std::path::Path;

/// One stored case.
pub struct Case {
    /// Its name in the JSON.
    pub name: String,
    /// The peers' best cost.
    pub best_cost: f64,
    /// The peers' best u*₀.
    pub best_u0: [f64; 2],
    /// rhcd's config for it.
    pub config: Config,
}

/// Every stored case.
pub fn cases() -> Vec<Case> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("tests/data/peer_nmpc.json")).unwrap();
    let data: serde_json::Value = serde_json::from_str(&text).unwrap();
    data["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|case| {
            let file = if case["bounded"].as_bool().unwrap() {
                "config/unicycle-constrained.toml"
            } else {
                "config/unicycle-nonlinear.toml"
            };
            let number = |v: &serde_json::Value| v.as_f64().unwrap();
            let p: Vec<f64> = case["initial_output"]
                .as_array()
                .unwrap()
                .iter()
                .map(number)
                .collect();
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
            let u0 = case["best_u0"].as_array().unwrap();
            Case {
                name: case["name"].as_str().unwrap().to_string(),
                best_cost: number(&case["best_cost"]),
                best_u0: [number(&u0[0]), number(&u0[1])],
                config: Config::parse(&edited, file, &Overrides::default()).unwrap(),
            }
        })
        .collect()
}
