//! The names of each `kind` (and of the strategies), asked of the serde
//! enums themselves so that no list of names is written twice.

use serde::Serialize;
use serde::de::DeserializeOwned;
use serde::de::value::{MapDeserializer, StrDeserializer};
use std::fmt;

/// A name no enum has.
const NOBODY: &str = "\u{0}";

/// The error serde's derived code raises at an unknown variant, holding the
/// variants it expected.
#[derive(Debug)]
struct Expected(&'static [&'static str]);

impl fmt::Display for Expected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "expected one of {:?}", self.0)
    }
}

impl std::error::Error for Expected {}

impl serde::de::Error for Expected {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Expected(&[])
    }
    fn unknown_variant(_: &str, expected: &'static [&'static str]) -> Self {
        Expected(expected)
    }
}

/// The names of `T`'s variants as the file writes them, in declaration
/// order: `T` is an enum tagged by `kind` or a plain enum of names.
pub fn names<T: DeserializeOwned>() -> &'static [&'static str] {
    let tagged = MapDeserializer::<_, Expected>::new(std::iter::once(("kind", NOBODY)));
    if let Err(Expected(names)) = T::deserialize(tagged)
        && !names.is_empty()
    {
        return names;
    }
    match T::deserialize(StrDeserializer::<Expected>::new(NOBODY)) {
        Err(Expected(names)) => names,
        Ok(_) => &[],
    }
}

/// The name of `T`'s default variant (its `kind`), as serde writes it.
pub fn default_name<T: Serialize + Default>() -> String {
    toml::Value::try_from(T::default())
        .ok()
        .and_then(|v| v.get("kind")?.as_str().map(str::to_string))
        .expect("a section's default serializes with its kind")
}

/// "a", "a or b", "a, b or c".
pub fn alternatives(names: &[&str]) -> String {
    match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((last, _)) => last.to_string(),
        None => String::new(),
    }
}
