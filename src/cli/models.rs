//! `rhcd models`: every model `model.kind` can name, with what the config,
//! the link and the record need to know of it.

use crate::model::registry;
use crate::model::{ModelInfo, Var};

/// The paper's two kinds, planned on by their own controllers.
const PAPER: [(&str, &str); 2] = [
    (
        "double_integrator",
        "the paper's controller: the output point as a double integrator (x1..x4; inputs u1, u2)",
    ),
    (
        "unicycle",
        "the paper's unicycle planned on directly (x, y, theta, v, omega; inputs F, tau)",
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
        "{}: {}\n  states     {}\n  angles     {}\n  inputs     {}\n  outputs    {}\n  set point  {}\n  parameters {}\n{constraints}",
        m.kind(),
        m.summary(),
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
    for (kind, what) in PAPER {
        text += &format!("{kind}: {what}\n");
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
}
