//! `[model]` and `[plant]` (and `[plant.robot]`) as serde reads them: their
//! `kind` is looked up before their keys are read, because the keys of a
//! model known by name are its parameters, which only its description
//! ([`crate::model::registry`]) knows. A paper kind is handed to its derived
//! enum, so its keys and errors are what they always were; a named one is
//! read here, refusing every key that is not one of the model's.
//!
//! The model's parameters are filled in with its declared defaults; the
//! plant's are kept as written, since each defaults to `[model]`'s value,
//! which validation resolves.

use super::kinds::names;
use super::raw::{PaperModel, PaperPlant, RawModel, RawPlant, substeps};
use crate::model::{ModelInfo, registry};
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::collections::BTreeMap;
use std::fmt;

/// `[model]` of a model known by name.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RawNamedModel {
    /// The model (`kind`).
    #[serde(rename = "kind", serialize_with = "kind")]
    pub info: &'static dyn ModelInfo,
    /// Every parameter by name: as written, else its declared default.
    #[serde(flatten)]
    pub parameters: BTreeMap<String, f64>,
}

/// `[plant]` (or `[plant.robot]`) of a model known by name.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RawNamedPlant {
    /// The model (`kind`).
    #[serde(rename = "kind", serialize_with = "kind")]
    pub info: &'static dyn ModelInfo,
    /// x(0), in the model's state.
    pub initial_state: Vec<f64>,
    /// RK4 steps per tick.
    pub substeps: u32,
    /// Samples a second (`state_rate`), if declared.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub state_rate: Option<f64>,
    /// The parameters written (the others are `[model]`'s).
    #[serde(flatten)]
    pub parameters: BTreeMap<String, f64>,
}

fn kind<S: Serializer>(info: &&'static dyn ModelInfo, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(info.kind())
}

/// What a `kind` names.
enum Kind {
    /// One of the derived enum's variants.
    Paper(String),
    /// A model known by name.
    Named(&'static dyn ModelInfo),
}

/// Reads a `kind`: a paper name (one of these), else a registered model's;
/// any other is serde's unknown variant, expecting the paper names (the
/// message validation writes lists the named kinds too, see `parse`).
struct KindSeed(&'static [&'static str]);

impl<'de> DeserializeSeed<'de> for KindSeed {
    type Value = Kind;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Kind, D::Error> {
        let name = String::deserialize(d)?;
        if self.0.contains(&name.as_str()) {
            Ok(Kind::Paper(name))
        } else if let Some(info) = registry::lookup(&name) {
            Ok(Kind::Named(info))
        } else {
            Err(de::Error::unknown_variant(&name, self.0))
        }
    }
}

/// A table read whole: its kind (if written) and its other keys.
struct Kinded(&'static [&'static str]);

impl<'de> Visitor<'de> for Kinded {
    type Value = (Option<Kind>, toml::Table);

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a table with a `kind`")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let (mut kind, mut table) = (None, toml::Table::new());
        while let Some(key) = map.next_key::<String>()? {
            if key == "kind" {
                kind = Some(map.next_value_seed(KindSeed(self.0))?);
            } else {
                table.insert(key, map.next_value::<toml::Value>()?);
            }
        }
        Ok((kind, table))
    }
}

/// `table` (with `kind` put back) read by the derived enum `T`, its error
/// raised as `E`'s with the same message.
fn paper<T: de::DeserializeOwned, E: de::Error>(
    kind: Option<String>,
    mut table: toml::Table,
) -> Result<T, E> {
    if let Some(k) = kind {
        table.insert("kind".into(), toml::Value::String(k));
    }
    T::deserialize(toml::Value::Table(table)).map_err(|e| E::custom(e.message()))
}

/// serde's message for an unknown field, the keys expected listed.
fn unknown_field<E: de::Error>(key: &str, expected: &[&str]) -> E {
    let listed: Vec<String> = expected.iter().map(|k| format!("`{k}`")).collect();
    let expected = match listed.as_slice() {
        [] => "there are no fields".to_string(),
        [one] => format!("expected {one}"),
        [a, b] => format!("expected {a} or {b}"),
        all => format!("expected one of {}", all.join(", ")),
    };
    E::custom(format_args!("unknown field `{key}`, {expected}"))
}

/// `v` read as a `T`, or `E`'s error naming `key`.
fn value<T: de::DeserializeOwned, E: de::Error>(key: &str, v: toml::Value) -> Result<T, E> {
    T::deserialize(v).map_err(|e| E::custom(format_args!("`{key}`: {}", e.message())))
}

/// The parameters of `info` in `table`, refusing any other key but `fixed`.
fn parameters<E: de::Error>(
    info: &dyn ModelInfo,
    table: &mut toml::Table,
    fixed: &[&str],
) -> Result<BTreeMap<String, f64>, E> {
    let declared: Vec<&str> = info.parameters().iter().map(|p| p.name).collect();
    let mut out = BTreeMap::new();
    for (key, v) in std::mem::take(table) {
        if fixed.contains(&key.as_str()) {
            table.insert(key, v);
        } else if declared.contains(&key.as_str()) {
            let v = value(&key, v)?;
            out.insert(key, v);
        } else {
            let expected: Vec<&str> = fixed.iter().chain(&declared).copied().collect();
            return Err(unknown_field(&key, &expected));
        }
    }
    Ok(out)
}

impl<'de> Deserialize<'de> for RawModel {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (kind, mut table) = d.deserialize_map(Kinded(names::<PaperModel>()))?;
        match kind {
            Some(Kind::Named(info)) => {
                let mut parameters = parameters(info, &mut table, &[])?;
                for p in info.parameters() {
                    parameters.entry(p.name.into()).or_insert(p.default);
                }
                Ok(Self::Named(RawNamedModel { info, parameters }))
            }
            Some(Kind::Paper(k)) => paper(Some(k), table).map(Self::Paper),
            None => paper(None, table).map(Self::Paper),
        }
    }
}

impl<'de> Deserialize<'de> for RawPlant {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (kind, mut table) = d.deserialize_map(Kinded(names::<PaperPlant>()))?;
        match kind {
            Some(Kind::Named(info)) => {
                let parameters = parameters(
                    info,
                    &mut table,
                    &["initial_state", "substeps", "state_rate"],
                )?;
                let initial_state = match table.remove("initial_state") {
                    Some(v) => value("initial_state", v)?,
                    None => return Err(de::Error::missing_field("initial_state")),
                };
                let substeps = match table.remove("substeps") {
                    Some(v) => value("substeps", v)?,
                    None => substeps(),
                };
                let state_rate = match table.remove("state_rate") {
                    Some(v) => Some(value("state_rate", v)?),
                    None => None,
                };
                Ok(Self::Named(RawNamedPlant {
                    info,
                    initial_state,
                    substeps,
                    state_rate,
                    parameters,
                }))
            }
            Some(Kind::Paper(k)) => paper(Some(k), table).map(Self::Paper),
            None => paper(None, table).map(Self::Paper),
        }
    }
}
