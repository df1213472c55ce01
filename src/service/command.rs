//! The control socket's commands and replies: one JSON object per line each
//! way (`docs/protocol.md`). Parsing and checking are pure: a command that
//! fails here changes nothing.

use crate::config::{ConfigError, echo};
use crate::control::{MAX_WAYPOINTS, Reference, SafetyConfig};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// One command: a JSON object on the socket (`{"cmd":"setpoint",…}`, its
/// fields by the names below) and, derived from the same enum so that the two
/// cannot drift apart, a subcommand of `rhcd ctl` (`setpoint X Y`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, clap::Subcommand)]
#[serde(tag = "cmd", rename_all = "snake_case", deny_unknown_fields)]
pub enum Command {
    /// Regulate to the point (X, Y) from the next interval boundary on.
    Setpoint {
        /// [pₓ, p_y], m.
        #[command(flatten)]
        point: Point,
    },
    /// Visit these points in turn, DWELL seconds each, cycling, from the
    /// next interval boundary on.
    Waypoints {
        /// Points as X,Y (m), in the order visited.
        #[arg(
            required = true,
            allow_negative_numbers = true,
            value_name = "X,Y",
            value_parser = Point::parse
        )]
        waypoints: Vec<Point>,
        /// Seconds at each point.
        #[arg(long)]
        dwell: f64,
    },
    /// The current summary, printed as `{"ok":true,"stats":{…}}`: the log's
    /// summary fields, by the same names, under `stats`.
    Stats,
    /// Hold the position the robot has at the next interval boundary.
    Pause,
    /// Back to the reference held before the pause.
    Resume,
    /// Re-read the config file, as SIGHUP does.
    Reload,
    /// Stop the daemon cleanly, as SIGTERM does.
    Stop,
}

/// A point of the output plane: `[pₓ, p_y]` on the socket; on the command
/// line two numbers (`setpoint X Y`) or one `X,Y` ([`Point::parse`]).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, clap::Args)]
#[serde(from = "[f64; 2]", into = "[f64; 2]")]
pub struct Point {
    /// pₓ, m.
    #[arg(allow_negative_numbers = true, value_parser = finite)]
    pub x: f64,
    /// p_y, m.
    #[arg(allow_negative_numbers = true, value_parser = finite)]
    pub y: f64,
}

/// Why a coordinate is refused: JSON has no NaN or infinity (serde_json
/// sends them as null), so left to the daemon they would come back as
/// "invalid type: null", which says nothing of the number typed.
const NOT_FINITE: &str = "the set point must be a finite number";

/// A coordinate typed on the command line, refused unless finite (clap
/// names the argument, `<X>` or `<Y>`).
fn finite(text: &str) -> Result<f64, String> {
    let v = text
        .trim()
        .parse::<f64>()
        .map_err(|_| format!("{text:?} is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(NOT_FINITE.into())
    }
}

impl Point {
    /// The point written `X,Y`, or why it is not one.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (x, y) = text.split_once(',').ok_or("expected X,Y")?;
        let num = |name: &str, v: &str| {
            finite(v).map_err(|e| match e.as_str() {
                NOT_FINITE => format!("{name} = {}: {NOT_FINITE}", v.trim()),
                _ => e,
            })
        };
        Ok(Self {
            x: num("X", x)?,
            y: num("Y", y)?,
        })
    }
}

impl From<[f64; 2]> for Point {
    fn from([x, y]: [f64; 2]) -> Self {
        Self { x, y }
    }
}

impl From<Point> for [f64; 2] {
    fn from(p: Point) -> Self {
        [p.x, p.y]
    }
}

impl Command {
    /// The command and its arguments as the log shows them: `setpoint (2, 2)`,
    /// `waypoints (1, 0) (0, 2) dwell 4 s`, `pause`.
    pub fn describe(&self) -> String {
        match self {
            Command::Setpoint { point } => format!("setpoint ({}, {})", point.x, point.y),
            Command::Waypoints { waypoints, dwell } => {
                let points: Vec<String> = waypoints
                    .iter()
                    .map(|p| format!("({}, {})", p.x, p.y))
                    .collect();
                format!("waypoints {} dwell {dwell} s", points.join(" "))
            }
            Command::Stats => "stats".into(),
            Command::Pause => "pause".into(),
            Command::Resume => "resume".into(),
            Command::Reload => "reload".into(),
            Command::Stop => "stop".into(),
        }
    }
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
/// at most [`MAX_WAYPOINTS`] points, each inside `safety.max_state` by its
/// margin ([`SafetyConfig::setpoint_limit`]). A model
/// whose set point has one coordinate (`coordinates`, its names) takes 0 as
/// each point's second number.
pub fn reference(
    cmd: &Command,
    safety: &SafetyConfig,
    coordinates: &[&str],
) -> Result<Option<Reference>, ConfigError> {
    let (points, dwell): (&[Point], f64) = match cmd {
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
        let v = Vector2::new(p.x, p.y);
        // Before the envelope, which a NaN fails with a misleading "outside".
        let names = [coordinates.first(), coordinates.get(1)];
        for ((c, name), fallback) in [p.x, p.y].into_iter().zip(names).zip(["x", "y"]) {
            if !c.is_finite() {
                return Err(invalid(
                    field(i),
                    format!("{:?}", <[f64; 2]>::from(*p)),
                    format!("{}: {NOT_FINITE}", name.unwrap_or(&fallback)),
                ));
            }
        }
        if !safety.holds_setpoint(v.norm()) {
            return Err(invalid(
                field(i),
                format!("{:?}", <[f64; 2]>::from(*p)),
                safety.outside_margin(),
            ));
        }
        if let [only] = coordinates
            && p.y != 0.0
        {
            return Err(invalid(
                field(i),
                format!("{:?}", <[f64; 2]>::from(*p)),
                format!("the model's set point is {only} alone: its second number must be 0"),
            ));
        }
        pts.push(v);
    }
    Ok(Some(Reference::new(&pts, dwell).expect("count checked")))
}

#[cfg(test)]
mod tests;
