//! The names `[ros2]` gives: topics and the namespace as ROS 2 names, the
//! node's name, frames and joints. Only what every ROS 2 layer accepts is
//! accepted (ROS 2's substitutions `~` and `{}` are not), so that a name the
//! config took is one the robot's side can subscribe to.

use super::super::ConfigError;
use super::super::limits::{MAX_ROS2_NAME, MAX_ROS2_TOPIC};
use super::check::{echo, invalid};

/// A string as an error message shows it: quoted, cut when long.
pub(super) fn quoted(s: &str) -> String {
    echo(format!("{s:?}"))
}

/// `s` at `key` has at most `max` characters.
fn short(key: &str, s: &str, max: usize, what: &str) -> Result<(), ConfigError> {
    let n = s.chars().count();
    if n > max {
        return Err(invalid(
            key,
            quoted(s),
            format!("{what} of {n} characters; at most {max}"),
        ));
    }
    Ok(())
}

/// Tokens of letters, digits and `_`, none starting with a digit, between
/// single `/`s, the last not empty: what a ROS 2 topic name and namespace
/// share. `what` names the kind of name in the message.
fn tokens(key: &str, s: &str, what: &str) -> Result<(), ConfigError> {
    let refuse = |why: &str| Err(invalid(key, quoted(s), format!("{what} {why}")));
    if let Some(c) = s
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '/'))
    {
        return refuse(&format!(
            "may hold only letters, digits, `_` and `/`, not {c:?}"
        ));
    }
    if s.contains("//") {
        return refuse("must not hold `//`");
    }
    if s.ends_with('/') {
        return refuse("must not end in `/`");
    }
    if s.split('/')
        .any(|t| t.starts_with(|c: char| c.is_ascii_digit()))
    {
        return refuse("must not start (nor any part of it after `/`) with a digit");
    }
    Ok(())
}

/// `ros2.namespace`: "" or an absolute ROS 2 namespace such as "/robot1".
pub(super) fn namespace(s: &str) -> Result<String, ConfigError> {
    let key = "ros2.namespace";
    if s.is_empty() {
        return Ok(String::new());
    }
    short(key, s, MAX_ROS2_TOPIC, "a namespace")?;
    if s == "/" {
        return Err(invalid(
            key,
            quoted(s),
            "the root namespace is written \"\"",
        ));
    }
    if !s.starts_with('/') {
        return Err(invalid(
            key,
            quoted(s),
            "a namespace starts with `/`, e.g. \"/robot1\"",
        ));
    }
    tokens(key, s, "a namespace")?;
    Ok(s.to_string())
}

/// A ROS 2 topic name, relative to `namespace` unless it starts with `/`;
/// the name with its namespace at most [`MAX_ROS2_TOPIC`] characters.
pub(super) fn topic(key: &str, s: &str, namespace: &str) -> Result<String, ConfigError> {
    if s.is_empty() {
        return Err(invalid(key, "\"\"", "a topic name, e.g. \"odom\""));
    }
    let n = if s.starts_with('/') {
        s.chars().count()
    } else {
        namespace.chars().count() + 1 + s.chars().count()
    };
    if n > MAX_ROS2_TOPIC {
        return Err(invalid(
            key,
            quoted(s),
            format!("a topic name of {n} characters with its namespace; at most {MAX_ROS2_TOPIC}"),
        ));
    }
    tokens(key, s, "a topic name")?;
    Ok(s.to_string())
}

/// [`topic`], or None for "" (the topic is not used).
pub(super) fn optional_topic(
    key: &str,
    s: &str,
    namespace: &str,
) -> Result<Option<String>, ConfigError> {
    match s {
        "" => Ok(None),
        s => topic(key, s, namespace).map(Some),
    }
}

/// `ros2.node_name`: a letter or `_`, then letters, digits and `_`.
pub(super) fn node_name(s: &str) -> Result<String, ConfigError> {
    let key = "ros2.node_name";
    short(key, s, MAX_ROS2_NAME, "a node name")?;
    let mut chars = s.chars();
    let first = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    if !first || !chars.all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(invalid(
            key,
            quoted(s),
            "a node name is a letter or `_`, then letters, digits and `_`, e.g. \"rhcd\"",
        ));
    }
    Ok(s.to_string())
}

/// A frame id or a joint name: any text, not too long, without control
/// characters ("" is a frame that accepts any).
pub(super) fn label(key: &str, s: &str, what: &str) -> Result<String, ConfigError> {
    short(key, s, MAX_ROS2_NAME, what)?;
    if s.chars().any(char::is_control) {
        return Err(invalid(
            key,
            quoted(s),
            format!("{what} must not hold control characters"),
        ));
    }
    Ok(s.to_string())
}

/// `ros2.state_joints`: distinct, non-empty joint names.
pub(super) fn joints(names: &[String]) -> Result<Vec<String>, ConfigError> {
    let mut seen = std::collections::HashMap::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        let key = format!("ros2.state_joints[{i}]");
        if name.is_empty() {
            return Err(invalid(&key, "\"\"", "a joint name, e.g. \"cart\""));
        }
        label(&key, name, "a joint name")?;
        if let Some(j) = seen.insert(name.as_str(), i) {
            return Err(invalid(
                &key,
                quoted(name),
                format!("the same joint as ros2.state_joints[{j}]: each joint is named once"),
            ));
        }
    }
    Ok(names.to_vec())
}
