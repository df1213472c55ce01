//! `Config::parse` on every section's errors: each is one line naming the key
//! (and the value) at fault, and the defaults are the documented ones. The
//! key declarations are tied to what serde and validation do in
//! [`declarations`].

use super::*;

mod consequences;
mod daemon;
mod declarations;
mod minimal;
mod named;
mod problem;
mod ranges;
mod rates;
mod registered;
mod ros2;
mod samples;
mod state_bounds;
mod units;

/// The smallest valid file: only the required keys.
pub(super) const MINIMAL: &str = r#"
[plant]
kind = "double_integrator"
initial_state = [6.0, 2.0, 5.0, -4.0]

[ocp]
horizon = 5.0
step = 0.05
q = [1.0, 1.0, 1.0, 1.0]
r = [1.0, 1.0]

[ocp.terminal]
kind = "care"

[control]
strategy = "modified"
sampling_period = 0.5
"#;

pub(super) fn parse(text: &str) -> Result<Config, ConfigError> {
    Config::parse(text, "test.toml", &raw::Overrides::default())
}

/// `MINIMAL` with `extra` appended (TOML tables may follow in any order).
pub(super) fn with(extra: &str) -> Result<Config, ConfigError> {
    parse(&format!("{MINIMAL}\n{extra}"))
}

/// `MINIMAL` with `from` replaced by `to`.
pub(super) fn edited(from: &str, to: &str) -> Result<Config, ConfigError> {
    assert!(MINIMAL.contains(from), "{from:?}");
    parse(&MINIMAL.replacen(from, to, 1))
}

/// The error's one line, checked to contain every needle.
pub(super) fn refused(result: Result<Config, ConfigError>, needles: &[&str]) {
    let err = result.expect_err("must be refused").to_string();
    assert_eq!(err.lines().count(), 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "{err:?} lacks {n:?}");
    }
}

/// `MINIMAL` with its plant as the robot of an external plant.
pub(super) fn external(robot_extra: &str, extra: &str) -> Result<Config, ConfigError> {
    let text = MINIMAL.replacen(
        "[plant]\nkind = \"double_integrator\"",
        &format!("[plant]\nkind = \"external\"\n\n[plant.robot]\nkind = \"double_integrator\"{robot_extra}"),
        1,
    );
    parse(&format!("{text}\n{extra}"))
}
