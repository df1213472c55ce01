//! The config file as loaded: what a reload reads again and compares with.
//!
//! It keeps the file's path and its keys as written, defaults filled in,
//! flattened to dotted keys. A key is compared as written: one written out
//! with the value it had by default is no change. The daemon holds it
//! without knowing the file's raw form.

use super::raw::{Overrides, PaperPlant, RawConfig, RawPlant};
use super::{Config, ConfigError, limits};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Reads the config file at `path`, whatever is there, within a bounded
/// time and memory ([`crate::os::read_regular`]): a FIFO, a device such as
/// /dev/zero or a directory is refused at once, and so is a file of more
/// than [`limits::MAX_CONFIG_BYTES`] bytes or one that grows past them while
/// it is read.
pub fn read_capped(path: &Path) -> Result<String, ConfigError> {
    use crate::os::BoundedReadError;
    let read_err = |source| ConfigError::Read {
        path: path.display().to_string(),
        source,
    };
    let refused = |reason: String| ConfigError::Invalid {
        key: "--config".into(),
        value: path.display().to_string(),
        reason,
    };
    let bytes = crate::os::read_regular(path, limits::MAX_CONFIG_BYTES).map_err(|e| match e {
        BoundedReadError::Io(source) => read_err(source),
        BoundedReadError::NotRegular => refused(e.to_string()),
        BoundedReadError::TooLarge { size, cap } => refused(format!(
            "{}; a configuration file is at most {cap} bytes",
            size.map_or("more bytes than its size said".into(), |n| format!(
                "{n} bytes"
            ))
        )),
    })?;
    String::from_utf8(bytes).map_err(|_| {
        read_err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        ))
    })
}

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
///
/// A TOML value holds a whole number up to 2⁶³ − 1 only, and a config's
/// counts and seeds are u64: such a key above that is kept as its exact
/// decimal text instead ([`exact`]), so that two seeds past 2⁶³ still
/// compare as written, and nothing here panics on a value start-up accepted.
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
    // A robot on ROS 2 reads `[ros2]` whether written or not: its keys are
    // there, at their defaults, so that a table of defaults is no change.
    let ros2 = matches!(raw.plant, RawPlant::Paper(PaperPlant::Ros2 { .. }));
    let mut out = BTreeMap::new();
    if ros2 && raw.ros2.is_none() {
        let mut raw = raw.clone();
        raw.ros2 = Some(Default::default());
        walk("", &exact::to_value(&raw), &mut out);
    } else {
        walk("", &exact::to_value(raw), &mut out);
    }
    out
}

mod exact;
