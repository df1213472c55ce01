//! `rhcd models`: every model `model.kind` can name, with what the config,
//! the link and the record need to know of it.

use crate::config::keys::{Key, plant};
use crate::model::registry;
use crate::model::{ModelInfo, Var};

/// The paper's two kinds, planned on by their own controllers, and the
/// robot's parameters each takes from `[plant]` (validated with those keys'
/// ranges, not with a named model's).
const PAPER: [(&str, &str, &[Key<f64>]); 2] = [
    (
        "double_integrator",
        "the paper's controller: the output point as a double integrator (x1..x4; inputs u1, u2)",
        &[],
    ),
    (
        "unicycle",
        "the paper's unicycle planned on directly (x, y, theta, v, omega; inputs F, tau)",
        &[plant::MASS, plant::INERTIA, plant::LA],
    ),
];

fn vars(v: &[Var]) -> String {
    v.iter()
        .map(|v| format!("{} ({})", v.name, v.unit))
        .collect::<Vec<_>>()
        .join(", ")
}

fn or_none(s: &str) -> &str {
    if s.is_empty() { "none" } else { s }
}

fn describe(m: &dyn ModelInfo) -> String {
    let params: Vec<String> = m
        .parameters()
        .iter()
        .map(|p| {
            let (lo, hi) = p.range;
            format!(
                "{} = {} {} ({}; {lo} to {hi})",
                p.name, p.default, p.unit, p.meaning
            )
        })
        .collect();
    format!("{}: {}\n{}", m.kind(), m.summary(), details(m, &params))
}

/// The lines under a model's name: its variables with their units, its
/// angles, parameters and constraints.
fn details(m: &dyn ModelInfo, params: &[String]) -> String {
    let (path, terminal) = m.constraints();
    let constraints = match (path.is_empty(), terminal.is_empty()) {
        (true, true) => String::new(),
        _ => format!(
            "  constraints g(x, u) <= 0: {}; g_N(x) <= 0: {}\n",
            or_none(&vars(path)),
            or_none(&vars(terminal))
        ),
    };
    let states = m.states();
    let angles: Vec<&str> = m.angles().iter().map(|&i| states[i].name).collect();
    format!(
        "  states     {}\n  angles     {}\n  inputs     {}\n  outputs    {}\n  set point  {}\n  parameters {}\n{constraints}",
        vars(&states),
        or_none(&angles.join(", ")),
        vars(&m.inputs()),
        vars(&m.outputs()),
        vars(m.setpoint()),
        if params.is_empty() {
            "none".to_string()
        } else {
            params.join("; ")
        }
    )
}

/// The listing: the paper's kinds, then each named model in full.
pub(super) fn list() -> String {
    let mut text = String::new();
    for ((kind, what, keys), m) in PAPER.into_iter().zip(registry::paper()) {
        debug_assert_eq!(kind, m.kind());
        let params: Vec<String> = keys
            .iter()
            .map(|k| {
                let range = k.range.describe().unwrap_or_default();
                format!("{} ({}; {range})", k.name, k.doc)
            })
            .collect();
        text += &format!("{kind}: {what}\n{}", details(m, &params));
    }
    for m in registry::all() {
        text += &describe(m);
    }
    text
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_listing_names_each_models_states_inputs_and_parameters() {
        let text = super::list();
        assert!(text.contains("cartpole: "), "{text}");
        assert!(text.contains("states     p (m), theta (rad), v (m/s), omega (rad/s)"));
        assert!(text.contains("inputs     F (N)"));
        // The pole's angle and the base's heading are taken the short way
        // round; the cart's position is not an angle.
        assert!(text.contains("omega (rad/s)\n  angles     theta\n  inputs     F (N)"));
        assert!(text.contains("theta (rad)\n  angles     theta\n  inputs     v (m/s)"));
        assert!(text.contains("cart_mass = 1 kg (mass M of the cart; 0.01 to 1000)"));
        assert!(text.contains("kinematic_unicycle: "));
        assert!(text.contains("inputs     v (m/s), omega (rad/s)"));
        assert!(text.contains("double_integrator: "));
    }

    #[test]
    fn the_papers_models_are_listed_with_units_as_the_named_ones() {
        let text = super::list();
        // The units as eq. 18-20 of the paper give them: positions in m,
        // the heading in rad, force in N and torque in N m; the double
        // integrator's inputs are the output point's accelerations.
        assert!(text.contains(
            "double_integrator: the paper's controller: the output point as a double integrator (x1..x4; inputs u1, u2)\n  states     x1 (m), x2 (m/s), x3 (m), x4 (m/s)\n  angles     none\n  inputs     u1 (m/s^2), u2 (m/s^2)\n"
        ), "{text}");
        assert!(text.contains(
            "  states     x (m), y (m), theta (rad), v (m/s), omega (rad/s)\n  angles     theta\n  inputs     F (N), tau (N m)\n  outputs    x1 (m), x2 (m/s), x3 (m), x4 (m/s)\n  set point  p_x (m), p_y (m)\n"
        ), "{text}");
        // Its robot's parameters are the [plant] keys, with their ranges.
        assert!(text.contains(
            "parameters plant.mass (the unicycle's mass M; between 0.000001 and 1000000 kg); plant.inertia"
        ), "{text}");
    }
}
