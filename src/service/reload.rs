//! What a reload may change: the keys that are safe to change while the
//! controller runs, and the first other key a new file changes.

use crate::config::Config;
use crate::config::raw::RawConfig;
use std::collections::BTreeMap;

/// The keys (and tables) a reload may change; the rest need a restart.
pub const RELOADABLE: [&str; 5] = [
    "reference",
    "report.summary_interval",
    "report.log_level",
    "faults",
    "safety",
];

/// True when `key` (dotted) is, or is inside, a reloadable key.
fn reloadable(key: &str) -> bool {
    RELOADABLE.iter().any(|r| {
        key == *r
            || key
                .strip_prefix(r)
                .is_some_and(|rest| rest.starts_with('.'))
    })
}

/// The file's keys with their values, defaults filled in, dotted.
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

/// The keys whose value differs between two files, in key order.
pub fn changed_keys(old: &RawConfig, new: &RawConfig) -> Vec<String> {
    let (a, b) = (flatten(old), flatten(new));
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

/// A reload that would change a key that needs a restart.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "reload refused: {key} changed ({old} -> {new}); only reference.*, report.summary_interval, report.log_level, faults.* and safety.* can change while running; the running config is kept"
)]
pub struct Refused {
    /// The first such key.
    pub key: String,
    /// Its value in the running config.
    pub old: String,
    /// Its value in the file.
    pub new: String,
}

/// The reloadable keys `new` changes, or the first other key it changes.
///
/// A key is compared as written with defaults filled in; one written out
/// with the value it had by default is no change (the validated configs,
/// safe parts aside, must then be equal too).
pub fn check(
    (old, old_raw): (&Config, &RawConfig),
    (new, new_raw): (&Config, &RawConfig),
) -> Result<Vec<String>, Refused> {
    let changed = changed_keys(old_raw, new_raw);
    let mut masked = new.clone();
    masked.reference = old.reference;
    masked.summary_interval = old.summary_interval;
    masked.log_level.clone_from(&old.log_level);
    masked.faults = old.faults;
    masked.safety = old.safety;
    if masked != *old {
        let (a, b) = (flatten(old_raw), flatten(new_raw));
        let show = |v: Option<&toml::Value>| {
            v.map_or("(unset)".to_string(), |v| {
                crate::config::echo(v.to_string())
            })
        };
        let key = changed
            .iter()
            .find(|k| !reloadable(k))
            .cloned()
            .unwrap_or_else(|| "a key".into());
        return Err(Refused {
            old: show(a.get(&key)),
            new: show(b.get(&key)),
            key,
        });
    }
    Ok(changed.into_iter().filter(|k| reloadable(k)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::raw::Overrides;

    const BASE: &str = "[plant]\nkind = \"double_integrator\"\ninitial_state = [1.0, 0.0, 0.0, 0.0]\n\n[ocp]\nhorizon = 2.0\nstep = 0.05\nq = [1.0, 1.0, 1.0, 1.0]\nr = [1.0, 1.0]\n\n[ocp.terminal]\nkind = \"care\"\n\n[control]\nstrategy = \"modified\"\nsampling_period = 0.5\n";

    fn load(text: &str) -> (Config, RawConfig) {
        let dir = std::env::temp_dir().join(format!("rhcd-reload-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        static FILES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = FILES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let path = dir.join(format!("{n}.toml"));
        std::fs::write(&path, text).unwrap();
        let loaded = Config::load_with_raw(&path, &Overrides::default()).unwrap();
        let _ = std::fs::remove_file(path);
        loaded
    }

    fn check_texts(old: &str, new: &str) -> Result<Vec<String>, Refused> {
        let (a, b) = (load(old), load(new));
        check((&a.0, &a.1), (&b.0, &b.1))
    }

    #[test]
    fn reloadable_keys_pass_others_are_named_and_written_out_defaults_are_no_change() {
        assert_eq!(check_texts(BASE, BASE), Ok(vec![]));
        let moved = format!(
            "{BASE}\n[reference]\nwaypoints = [[1.0, 2.0]]\ndwell = 3.0\n\n[safety]\nmax_state = 50.0\n"
        );
        assert_eq!(
            check_texts(BASE, &moved),
            Ok(vec![
                "reference.dwell".to_string(),
                "reference.waypoints".into(),
                "safety.max_state".into()
            ])
        );
        let horizon = BASE.replace("horizon = 2.0", "horizon = 3.0");
        let refused = check_texts(
            &moved,
            &(horizon + "\n[reference]\nwaypoints = [[0.0, 1.0]]\ndwell = 3.0\n"),
        )
        .unwrap_err();
        assert_eq!(
            (
                refused.key.as_str(),
                refused.old.as_str(),
                refused.new.as_str()
            ),
            ("ocp.horizon", "2.0", "3.0")
        );
        // Q written as its full matrix instead of its diagonal: the same config.
        let full = BASE.replace(
            "q = [1.0, 1.0, 1.0, 1.0]",
            "q = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]",
        );
        assert_eq!(check_texts(BASE, &full), Ok(vec![]));
        let socket = format!("{BASE}\n[service]\ncontrol_socket = \"/tmp/x.sock\"\n");
        assert_eq!(
            check_texts(BASE, &socket).unwrap_err().key,
            "service.control_socket"
        );
    }
}
