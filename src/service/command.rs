//! The control socket's commands and replies: one JSON object per line each
//! way (`docs/protocol.md`). Parsing and checking are pure: a command that
//! fails here changes nothing.

use crate::config::{ConfigError, echo};
use crate::control::{MAX_WAYPOINTS, Reference};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// One command as sent.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "cmd", rename_all = "snake_case", deny_unknown_fields)]
pub enum Command {
    /// Regulate to one point from the next interval boundary on.
    Setpoint {
        /// [pₓ, p_y], m.
        point: [f64; 2],
    },
    /// Visit `waypoints` in turn, `dwell` seconds each, cycling, from the
    /// next interval boundary on.
    Waypoints {
        /// [pₓ, p_y] pairs, m.
        waypoints: Vec<[f64; 2]>,
        /// Seconds at each.
        dwell: f64,
    },
    /// The current summary.
    Stats,
    /// Hold the position the robot has at the next interval boundary.
    Pause,
    /// Back to the reference held before `pause`.
    Resume,
    /// Re-read the config file (what SIGHUP does).
    Reload,
    /// Stop the daemon cleanly (what SIGTERM does).
    Stop,
}

/// One reply, as sent back.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
pub struct Reply {
    /// The command was carried out.
    pub ok: bool,
    /// Why not, in one line.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub error: Option<String>,
    /// `stats`: the summary, with the log's field names.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub stats: Option<serde_json::Value>,
    /// `reload`: the keys that changed.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub changed: Option<Vec<String>>,
}

impl Reply {
    /// Done.
    pub fn done() -> Self {
        Self {
            ok: true,
            ..Self::default()
        }
    }

    /// Refused, for `why`.
    pub fn error(why: impl std::fmt::Display) -> Self {
        Self {
            ok: false,
            error: Some(why.to_string()),
            ..Self::default()
        }
    }

    /// The reply as one line (with its newline).
    pub fn to_line(&self) -> String {
        serde_json::to_string(self).expect("a reply serializes") + "\n"
    }
}

/// The command on `line`, or why it is not one. serde lets the commands
/// without arguments (`stats`, …) carry unknown keys; they are refused here.
pub fn parse(line: &str) -> Result<Command, String> {
    let bad = |e: String| format!("bad command: {e}");
    let value: serde_json::Value =
        serde_json::from_str(line.trim_end()).map_err(|e| bad(e.to_string()))?;
    let extra = value
        .as_object()
        .and_then(|o| o.keys().find(|k| *k != "cmd").cloned());
    let cmd: Command = serde_json::from_value(value).map_err(|e| bad(e.to_string()))?;
    let bare = !matches!(cmd, Command::Setpoint { .. } | Command::Waypoints { .. });
    match extra {
        Some(key) if bare => Err(bad(format!("unknown field `{key}`"))),
        _ => Ok(cmd),
    }
}

/// The reference a `setpoint` or `waypoints` command asks for, checked as
/// the config's `[reference]` is: finite numbers, a positive finite dwell,
/// at most [`MAX_WAYPOINTS`] points, each inside `safety.max_state`.
pub fn reference(cmd: &Command, max_state: f64) -> Result<Option<Reference>, ConfigError> {
    let (points, dwell): (&[[f64; 2]], f64) = match cmd {
        Command::Setpoint { point } => (std::slice::from_ref(point), 1.0),
        Command::Waypoints { waypoints, dwell } => (waypoints, *dwell),
        _ => return Ok(None),
    };
    let field = match cmd {
        Command::Setpoint { .. } => |_| "point".to_string(),
        _ => |i| format!("waypoints[{i}]"),
    };
    let invalid = |key: String, value: String, reason: String| ConfigError::Invalid {
        key,
        value: echo(value),
        reason,
    };
    if !(dwell.is_finite() && dwell > 0.0) {
        return Err(invalid(
            "dwell".into(),
            dwell.to_string(),
            "must be a positive number of seconds".into(),
        ));
    }
    if points.is_empty() || points.len() > MAX_WAYPOINTS {
        return Err(invalid(
            "waypoints".into(),
            format!("({} points)", points.len()),
            format!("1 to {MAX_WAYPOINTS} points"),
        ));
    }
    let mut pts = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let v = Vector2::from(*p);
        if v.norm().is_nan() || v.norm() >= max_state {
            return Err(invalid(
                field(i),
                format!("{p:?}"),
                format!("outside safety.max_state = {max_state}"),
            ));
        }
        pts.push(v);
    }
    Ok(Some(Reference::new(&pts, dwell).expect("count checked")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_parse_and_bad_ones_are_refused() {
        assert_eq!(
            parse(r#"{"cmd":"setpoint","point":[1.5,-2]}"#),
            Ok(Command::Setpoint { point: [1.5, -2.0] })
        );
        assert_eq!(parse(r#"{"cmd":"stats"}"#), Ok(Command::Stats));
        for bad in [
            "",
            "{}",
            r#"{"cmd":"fly"}"#,
            r#"{"cmd":"setpoint"}"#,
            r#"{"cmd":"setpoint","point":[1]}"#,
            r#"{"cmd":"setpoint","point":[1,2],"speed":3}"#,
            r#"{"cmd":"setpoint","point":[1e999,0]}"#,
            r#"{"cmd":"stats","extra":1}"#,
        ] {
            assert!(parse(bad).is_err(), "{bad}");
        }
        let far = Command::Setpoint { point: [3.0, 4.0] };
        let e = reference(&far, 5.0).unwrap_err().to_string();
        assert!(
            e.contains("point") && e.contains("safety.max_state = 5"),
            "{e}"
        );
        let ok = reference(&far, 5.1).unwrap().unwrap();
        assert_eq!(ok.waypoints(), &[Vector2::new(3.0, 4.0)]);
        let zero_dwell = Command::Waypoints {
            waypoints: vec![[0.0, 0.0]],
            dwell: 0.0,
        };
        assert!(
            reference(&zero_dwell, 5.0)
                .unwrap_err()
                .to_string()
                .contains("dwell")
        );
        let none = Command::Waypoints {
            waypoints: vec![],
            dwell: 1.0,
        };
        assert!(reference(&none, 5.0).is_err());
    }
}
