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
mod tests {
    use super::*;

    /// The envelope of radius `max_state` over every state.
    fn envelope(max_state: f64) -> SafetyConfig {
        SafetyConfig {
            max_sample_age: 1,
            hold_ticks: 1,
            recovery_ticks: 1,
            max_state,
            envelope: crate::control::Envelope::ALL,
        }
    }

    #[test]
    fn commands_parse_and_bad_ones_are_refused() {
        assert_eq!(
            parse(r#"{"cmd":"setpoint","point":[1.5,-2]}"#),
            Ok(Command::Setpoint {
                point: [1.5, -2.0].into()
            })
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
        let far = Command::Setpoint {
            point: [3.0, 4.0].into(),
        };
        let plane = ["p_x", "p_y"];
        let e = reference(&far, &envelope(5.0), &plane)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("point") && e.contains("safety.max_state = 5"),
            "{e}"
        );
        // Inside the envelope but within its margin of the edge.
        let e = reference(&far, &envelope(5.5), &plane)
            .unwrap_err()
            .to_string();
        assert!(e.contains("margin of 10%"), "{e}");
        let ok = reference(&far, &envelope(5.6), &plane).unwrap().unwrap();
        assert_eq!(ok.waypoints(), &[Vector2::new(3.0, 4.0)]);
        // A cart's set point is its position alone.
        let e = reference(&far, &envelope(5.6), &["p"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("set point is p alone"), "{e}");
        // A NaN (as a ROS 2 message may carry) is named, not "outside".
        let nan = Command::Setpoint {
            point: [0.5, f64::NAN].into(),
        };
        let e = reference(&nan, &envelope(5.6), &plane)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "point = [0.5, NaN]: p_y: the set point must be a finite number"
        );
        let cart = Command::Setpoint {
            point: [0.5, 0.0].into(),
        };
        assert!(reference(&cart, &envelope(5.6), &["p"]).unwrap().is_some());
        let zero_dwell = Command::Waypoints {
            waypoints: vec![[0.0, 0.0].into()],
            dwell: 0.0,
        };
        assert!(
            reference(&zero_dwell, &envelope(5.0), &plane)
                .unwrap_err()
                .to_string()
                .contains("dwell")
        );
        let none = Command::Waypoints {
            waypoints: vec![],
            dwell: 1.0,
        };
        assert!(reference(&none, &envelope(5.0), &plane).is_err());
    }

    /// `rhcd ctl`'s subcommands are the commands: each parses to the very
    /// line the protocol page documents.
    #[test]
    fn the_command_line_and_the_socket_speak_the_same_commands() {
        use clap::Parser;
        #[derive(clap::Parser)]
        struct Ctl {
            #[command(subcommand)]
            command: Command,
        }
        let line = |args: &[&str]| {
            let ctl = Ctl::try_parse_from(std::iter::once("ctl").chain(args.iter().copied()))
                .unwrap_or_else(|e| panic!("{args:?}: {e}"));
            let line = serde_json::to_string(&ctl.command).unwrap();
            assert_eq!(parse(&line), Ok(ctl.command), "{line}");
            line
        };
        assert_eq!(
            line(&["setpoint", "1", "-1"]),
            r#"{"cmd":"setpoint","point":[1.0,-1.0]}"#
        );
        assert_eq!(
            line(&["waypoints", "--dwell", "4", "0,0", "2,-1.5"]),
            r#"{"cmd":"waypoints","waypoints":[[0.0,0.0],[2.0,-1.5]],"dwell":4.0}"#
        );
        for bare in ["stats", "pause", "resume", "reload", "stop"] {
            assert_eq!(line(&[bare]), format!(r#"{{"cmd":"{bare}"}}"#));
        }
        for bad in [
            &["setpoint", "1"][..],
            &["setpoint", "1,2"],
            &["waypoints", "--dwell", "4"],
            &["waypoints", "--dwell", "4", "1;2"],
            &["waypoints", "--dwell", "4", "1,y"],
            &["stats", "1"],
        ] {
            assert!(
                Ctl::try_parse_from(std::iter::once("ctl").chain(bad.iter().copied())).is_err(),
                "{bad:?}"
            );
        }
        assert_eq!(Point::parse("1;2").unwrap_err(), "expected X,Y");
        assert_eq!(Point::parse(" 1, y").unwrap_err(), "\" y\" is not a number");
        // Not sent as null (JSON's NaN and infinity): refused, the coordinate named.
        for (args, said) in [
            (&["setpoint", "nan", "0"][..], "for '<X>': "),
            (&["setpoint", "0", "inf"], "for '<Y>': "),
            (&["waypoints", "--dwell", "4", "0,0", "inf,1"], "X = inf: "),
        ] {
            let e = Ctl::try_parse_from(std::iter::once("ctl").chain(args.iter().copied()))
                .err()
                .unwrap_or_else(|| panic!("{args:?} parsed"))
                .to_string();
            assert!(
                e.contains(said) && e.contains("the set point must be a finite number"),
                "{args:?}: {e}"
            );
        }
    }
}
