//! TOML text → the raw structs, with every error on one line naming the file
//! position and the key path; an unknown `kind` is named like a bad value.

use super::ConfigError;
use super::kinds::{alternatives, names};
use super::raw::{RawConfig, RawDisturbance, RawModel, RawPlant, RawTerminal};
use super::{suggest, time_hint};
use crate::control::Strategy;
use crate::model::registry;

/// What a `kind` (or the strategy) at `key` names, and the names its enum
/// accepts; a model or plant may also be any model known by name.
fn kinds(key: &str) -> Option<(&'static str, Vec<&'static str>)> {
    let named = || registry::all().into_iter().map(|m| m.kind());
    Some(match key {
        "model.kind" => (
            "model",
            names::<RawModel>().iter().copied().chain(named()).collect(),
        ),
        "plant.kind" | "plant.robot.kind" => (
            "plant",
            names::<RawPlant>().iter().copied().chain(named()).collect(),
        ),
        "disturbance.kind" => ("disturbance", names::<RawDisturbance>().to_vec()),
        "ocp.terminal.kind" => ("terminal cost", names::<RawTerminal>().to_vec()),
        "control.strategy" => ("strategy", names::<Strategy>().to_vec()),
        _ => return None,
    })
}

/// The one-line error for an unknown name at `key`.
pub(super) fn unknown_kind(key: &str, value: &str) -> ConfigError {
    let (noun, expected, hint) = match kinds(key) {
        Some((noun, names)) => {
            let hint = suggest::closest(value, names.iter().copied())
                .map_or(String::new(), |n| format!("; did you mean {n}?"));
            (noun, alternatives(&names), hint)
        }
        None => ("value", "see docs/configuration.md".into(), String::new()),
    };
    ConfigError::Invalid {
        key: key.into(),
        value: format!("{value:?}"),
        reason: format!("unknown {noun} (expected {expected}{hint})"),
    }
}

/// 1-based line and column of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

/// Parses TOML into the raw structs, with errors on one line that name the
/// file position and the key path.
pub fn parse(text: &str, origin: &str) -> Result<RawConfig, ConfigError> {
    let located = |e: &toml::de::Error| match e.span() {
        Some(span) => {
            let (l, c) = line_col(text, span.start);
            format!("{origin}:{l}:{c}")
        }
        None => origin.to_string(),
    };
    let one_line = |m: &str| m.trim().replace('\n', " ");
    let de = toml::Deserializer::parse(text).map_err(|e| ConfigError::Parse {
        location: located(&e),
        message: one_line(e.message()),
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let mut message = one_line(inner.message());
        message += &suggest::for_unknown_field(&message);
        if let Some(said) = time_hint::rewrite(&path, &message) {
            message = said;
        }
        // An unknown kind is named like any other bad value.
        let variant = message
            .strip_prefix("unknown variant `")
            .and_then(|m| m.split_once('`'))
            .map(|(v, _)| v);
        // The only kind read inside `[plant]` as a whole is its robot's.
        let kind_key = match path.as_str() {
            "plant" => "plant.robot.kind",
            p => p,
        };
        if let Some(v) = variant
            && kinds(kind_key).is_some()
        {
            return unknown_kind(kind_key, v);
        }
        let key = if path == "." {
            String::new()
        } else {
            format!(": {path}")
        };
        ConfigError::Parse {
            location: format!("{}{key}", located(&inner)),
            message,
        }
    })
}
