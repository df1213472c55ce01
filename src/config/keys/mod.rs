//! Every key of the configuration file, declared once: its dotted name, its
//! type (the `T` of [`Key`]), its default, the range validation enforces and
//! the line docs/configuration.md's key table shows. The raw structs take
//! their defaults from here, validation checks ranges through
//! [`Key::check`], and the key table is made from them; the tests tie each
//! to what serde and validation do, so a key added in one place only is
//! caught. The `kind` keys, whose names are asked of the raw enums, and the
//! list of every key sit above both the keys and the raw structs, in
//! [`super::catalogue`].

mod daemon;
mod problem;
mod range;
pub mod ros2;
mod value;

pub use daemon::{faults, link, realtime, report, safety, service};
pub use problem::{control, disturbance, estimator, ocp, plant, reference, simulation};
pub use range::Range;
pub use value::{KeyType, Structured};

use super::ConfigError;

/// What a key is when the file leaves it out.
#[derive(Clone, Copy, Debug)]
pub enum Absent<T: 'static> {
    /// The file must give it.
    Required,
    /// The file must give it for this `kind` (the only one that has it).
    RequiredFor(&'static str),
    /// The file must give it for each of these `kind`s (the only ones that
    /// have it).
    RequiredForEach(&'static [&'static str]),
    /// Absent means none (an `Option` of the raw struct).
    Unset,
    /// This value.
    Is(T),
    /// This value for the `kind` named; the other kinds that have the key
    /// require it.
    For(&'static str, T),
    /// The name of the section's default `kind`, as serde writes it.
    Kind(fn() -> String),
    /// Absent (an `Option` of the raw struct), validation chooses it from
    /// other keys; the key table's cell says from what (`by the model`).
    Chosen(&'static str),
}

/// One key.
#[derive(Clone, Copy, Debug)]
pub struct Key<T: 'static> {
    /// The dotted name, as errors and the key table write it.
    pub name: &'static str,
    /// What it is when the file leaves it out.
    pub default: Absent<T>,
    /// What validation accepts.
    pub range: Range,
    /// Its line in the key table.
    pub doc: &'static str,
}

impl<T: Copy> Key<T> {
    /// The declared default value.
    ///
    /// # Panics
    /// When the key declares none: a raw struct asked for a default the
    /// declaration does not give (the key-set tests catch it).
    pub fn value(&self) -> T {
        match self.default {
            Absent::Is(v) | Absent::For(_, v) => v,
            _ => panic!("{} declares no default value", self.name),
        }
    }
}

impl<T: Copy + Into<f64>> Key<T> {
    /// `v` when the declared range holds it, else the one-line error naming
    /// the key.
    pub fn check(&self, v: T) -> Result<T, ConfigError> {
        self.check_as(self.name, v)
    }

    /// [`Key::check`] under another name (`plant.robot.mass` for `plant.mass`).
    pub fn check_as(&self, name: &str, v: T) -> Result<T, ConfigError> {
        self.range.check(name, v.into(), None).map(|_| v)
    }

    /// [`Key::check`] for a range counted in ticks of `tick` seconds.
    pub fn check_ticks(&self, v: T, tick: f64) -> Result<T, ConfigError> {
        self.range.check(self.name, v.into(), Some(tick)).map(|_| v)
    }
}

/// What the file leaves out becomes, as the tests and the key table see it.
#[derive(Clone, Debug, PartialEq)]
pub enum Fill {
    /// The file must give the key.
    Required,
    /// The file must give it for these `kind`s.
    RequiredFor(Vec<&'static str>),
    /// Absent means none.
    Unset,
    /// Absent, validation chooses it (the key table's cell says from what).
    Chosen(&'static str),
    /// This value (for every kind that has the key, or for the one named).
    Value(Option<&'static str>, toml::Value),
}

/// A [`Key`] of any type.
pub trait Declared: Sync {
    /// The dotted name.
    fn name(&self) -> &'static str;
    /// The key table's line.
    fn doc(&self) -> &'static str;
    /// The declared range.
    fn range(&self) -> Range;
    /// The default.
    fn fill(&self) -> Fill;
    /// True when `v` is a value of the key's type.
    fn admits(&self, v: &toml::Value) -> bool;
    /// True when the key takes whole numbers.
    fn integer(&self) -> bool;
}

impl<T: KeyType> Declared for Key<T> {
    fn name(&self) -> &'static str {
        self.name
    }
    fn doc(&self) -> &'static str {
        self.doc
    }
    fn range(&self) -> Range {
        self.range
    }
    fn fill(&self) -> Fill {
        match self.default {
            Absent::Required => Fill::Required,
            Absent::RequiredFor(kind) => Fill::RequiredFor(vec![kind]),
            Absent::RequiredForEach(kinds) => Fill::RequiredFor(kinds.to_vec()),
            Absent::Unset => Fill::Unset,
            Absent::Chosen(how) => Fill::Chosen(how),
            Absent::Is(v) => Fill::Value(None, v.toml()),
            Absent::For(kind, v) => Fill::Value(Some(kind), v.toml()),
            Absent::Kind(name) => Fill::Value(None, toml::Value::String(name())),
        }
    }
    fn admits(&self, v: &toml::Value) -> bool {
        T::admits(v)
    }
    fn integer(&self) -> bool {
        T::INTEGER
    }
}

/// A default as the key table writes it.
pub fn default_cell(fill: &Fill) -> String {
    match fill {
        Fill::Required => "required".into(),
        Fill::RequiredFor(kinds) => {
            let kinds: Vec<String> = kinds.iter().map(|k| format!("`{k}`")).collect();
            format!(
                "required for {}",
                super::kinds::alternatives(&kinds.iter().map(String::as_str).collect::<Vec<_>>())
            )
        }
        Fill::Unset => "none".into(),
        Fill::Chosen(how) => how.to_string(),
        Fill::Value(kind, v) => {
            let shown = value::shown(v);
            match kind {
                Some(kind) => format!("{shown} (`{kind}`)"),
                None => shown,
            }
        }
    }
}
