//! The config file as loaded: what a reload reads again and compares with.
//!
//! It keeps the file's path and its keys as written, defaults filled in,
//! flattened to dotted keys. A key is compared as written: one written out
//! with the value it had by default is no change. The daemon holds it
//! without knowing the file's raw form.

use super::raw::{Overrides, RawConfig};
use super::{Config, ConfigError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A config file as it was loaded.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedFile {
    path: PathBuf,
    /// The file's keys with their values, defaults filled in, dotted.
    keys: BTreeMap<String, toml::Value>,
}

impl LoadedFile {
    pub(super) fn new(path: &Path, raw: &RawConfig) -> Self {
        Self {
            path: path.to_path_buf(),
            keys: flatten(raw),
        }
    }

    /// Where the file is.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Reads, parses and validates the file again (without overrides, as the
    /// daemon loads it).
    pub fn reload(&self) -> Result<(Config, LoadedFile), ConfigError> {
        Config::load_file(&self.path, &Overrides::default())
    }

    /// The keys whose value differs between this file and `newer`, in key order.
    pub fn changed_keys(&self, newer: &LoadedFile) -> Vec<String> {
        let (a, b) = (&self.keys, &newer.keys);
        let mut keys: Vec<String> = a
            .keys()
            .chain(b.keys())
            .filter(|k| a.get(*k) != b.get(*k))
            .cloned()
            .collect();
        keys.sort();
        keys.dedup();
        keys
    }

    /// The value of the dotted `key` as a message shows it (`(unset)` when
    /// the file has none).
    pub fn shown(&self, key: &str) -> String {
        self.keys
            .get(key)
            .map_or("(unset)".to_string(), |v| super::echo(v.to_string()))
    }

    /// The dotted keys and their values (tests change them one at a time).
    #[cfg(test)]
    pub(crate) fn keys(&self) -> &BTreeMap<String, toml::Value> {
        &self.keys
    }
}

/// The file's keys with their values, dotted.
fn flatten(raw: &RawConfig) -> BTreeMap<String, toml::Value> {
    fn walk(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, toml::Value>) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&key, v, out);
                }
            }
            other => {
                out.insert(prefix.to_string(), other.clone());
            }
        }
    }
    let mut out = BTreeMap::new();
    let value = toml::Value::try_from(raw).expect("a parsed config serializes");
    walk("", &value, &mut out);
    out
}
