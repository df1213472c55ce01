//! The Rust types keys are declared with, as TOML values.

/// A key checked as a whole by validation: a list, a matrix, a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Structured;

/// A type a key can be declared with.
pub trait KeyType: Copy + Sync + 'static {
    /// True for whole numbers.
    const INTEGER: bool = false;
    /// The value as TOML writes it.
    fn toml(self) -> toml::Value;
    /// True when the TOML value is one of this type.
    fn admits(v: &toml::Value) -> bool;
}

macro_rules! integer {
    ($($t:ty),*) => {$(
        impl KeyType for $t {
            const INTEGER: bool = true;
            fn toml(self) -> toml::Value {
                toml::Value::Integer(i64::try_from(self).expect("a default fits TOML's integers"))
            }
            fn admits(v: &toml::Value) -> bool {
                v.as_integer().is_some_and(|i| <$t>::try_from(i).is_ok())
            }
        }
    )*};
}
integer!(u32, u64, usize, i32);

impl KeyType for f64 {
    fn toml(self) -> toml::Value {
        toml::Value::Float(self)
    }
    fn admits(v: &toml::Value) -> bool {
        v.is_float()
    }
}

impl KeyType for bool {
    fn toml(self) -> toml::Value {
        toml::Value::Boolean(self)
    }
    fn admits(v: &toml::Value) -> bool {
        v.is_bool()
    }
}

impl KeyType for &'static str {
    fn toml(self) -> toml::Value {
        toml::Value::String(self.into())
    }
    fn admits(v: &toml::Value) -> bool {
        v.is_str()
    }
}

impl KeyType for &'static [&'static str] {
    fn toml(self) -> toml::Value {
        toml::Value::Array(self.iter().map(|s| s.toml()).collect())
    }
    fn admits(v: &toml::Value) -> bool {
        v.as_array().is_some_and(|a| a.iter().all(|s| s.is_str()))
    }
}

impl KeyType for Structured {
    fn toml(self) -> toml::Value {
        unreachable!("a structured key declares no default value")
    }
    fn admits(v: &toml::Value) -> bool {
        v.is_array() || v.is_table()
    }
}

/// A default as the key table writes it: strings in backticks, ∞ for infinity.
pub(super) fn shown(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) if f.is_infinite() => "∞".into(),
        toml::Value::Float(f) => f.to_string(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::String(s) if s.is_empty() => "`\"\"`".into(),
        toml::Value::String(s) => format!("`{s}`"),
        toml::Value::Array(a) => {
            let items: Vec<String> = a
                .iter()
                .map(|s| format!("{:?}", s.as_str().unwrap_or_default()))
                .collect();
            format!("`[{}]`", items.join(","))
        }
        other => other.to_string(),
    }
}
