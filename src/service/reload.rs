//! What a reload may change: the first key a new file changes that is not
//! [`Reloadable`], or the reloadable keys it changed.

use crate::config::{Config, LoadedFile, Reloadable};

/// A reload that would change a key that needs a restart.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "reload refused: {key} changed ({old} -> {new}); only {} can change while running; the running config is kept",
    Reloadable::described()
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
/// with the value it had by default is no change. The validated configs,
/// their [`Reloadable`] parts aside, must then be equal too.
pub fn check(
    (old, old_file): (&Config, &LoadedFile),
    (new, new_file): (&Config, &LoadedFile),
) -> Result<Vec<String>, Refused> {
    let changed = old_file.changed_keys(new_file);
    if new.with_reloadable(old.reloadable()) != *old {
        let key = changed
            .iter()
            .find(|k| !Reloadable::covers(k))
            .cloned()
            .unwrap_or_else(|| "a key".into());
        return Err(Refused {
            old: old_file.shown(&key),
            new: new_file.shown(&key),
            key,
        });
    }
    Ok(changed
        .into_iter()
        .filter(|k| Reloadable::covers(k))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::raw::Overrides;
    use std::path::PathBuf;

    const BASE: &str = "[plant]\nkind = \"double_integrator\"\ninitial_state = [1.0, 0.0, 0.0, 0.0]\n\n[ocp]\nhorizon = 2.0\nstep = 0.05\nq = [1.0, 1.0, 1.0, 1.0]\nr = [1.0, 1.0]\n\n[ocp.terminal]\nkind = \"care\"\n\n[control]\nstrategy = \"modified\"\nsampling_period = 0.5\n";

    fn temp_file(text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rhcd-reload-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        static FILES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = FILES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let path = dir.join(format!("{n}.toml"));
        std::fs::write(&path, text).unwrap();
        path
    }

    fn try_load(text: &str) -> Result<(Config, LoadedFile), crate::config::ConfigError> {
        let path = temp_file(text);
        let loaded = Config::load_file(&path, &Overrides::default());
        let _ = std::fs::remove_file(path);
        loaded
    }

    fn load(text: &str) -> (Config, LoadedFile) {
        try_load(text).unwrap()
    }

    fn check_texts(old: &str, new: &str) -> Result<Vec<String>, Refused> {
        let (a, b) = (load(old), load(new));
        check((&a.0, &a.1), (&b.0, &b.1))
    }

    /// The file `keys` make (dotted keys back into tables).
    fn unflatten(keys: &std::collections::BTreeMap<String, toml::Value>) -> String {
        let mut root = toml::Table::new();
        for (key, value) in keys {
            let mut parts: Vec<&str> = key.split('.').collect();
            let leaf = parts.pop().unwrap();
            let mut table = &mut root;
            for p in parts {
                table = table
                    .entry(p)
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .unwrap();
            }
            table.insert(leaf.to_string(), value.clone());
        }
        toml::to_string(&root).unwrap()
    }

    /// `v` changed: numbers moved (in arrays too), booleans flipped, a
    /// string extended (a log filter stays one); None when it cannot be.
    fn moved(v: &toml::Value) -> Option<toml::Value> {
        use toml::Value;
        Some(match v {
            Value::Float(x) => Value::Float(x * 1.25 + 0.125),
            Value::Integer(i) => Value::Integer(i + 1),
            Value::Boolean(b) => Value::Boolean(!b),
            Value::String(s) => Value::String(format!("{s},rhcd=debug")),
            Value::Array(a) => Value::Array(a.iter().map(moved).collect::<Option<_>>()?),
            _ => return None,
        })
    }

    /// Every key of the file, defaults filled in, changed alone: a change
    /// of a key under [`Reloadable::KEYS`] is accepted and named; a change
    /// of any other key is refused and named, unless the validated config
    /// is the same (a key the chosen kinds do not read).
    #[test]
    fn every_key_under_the_reloadable_names_is_accepted_and_no_other() {
        let base = format!("{BASE}\n[reference]\nwaypoints = [[1.0, 2.0]]\ndwell = 3.0\n");
        let (old, old_file) = load(&base);
        let (mut tried, mut refused) = (std::collections::BTreeSet::new(), 0);
        for (key, value) in old_file.keys() {
            let Some(changed) = moved(value).filter(|c| c != value) else {
                continue; // not a value to move, or an infinite bound
            };
            let mut keys = old_file.keys().clone();
            keys.insert(key.clone(), changed);
            let Ok((new, new_file)) = try_load(&unflatten(&keys)) else {
                continue;
            };
            let verdict = check((&old, &old_file), (&new, &new_file));
            if Reloadable::covers(key) {
                assert_eq!(verdict, Ok(vec![key.clone()]), "{key}");
                let name = Reloadable::KEYS
                    .iter()
                    .find(|k| key == k.name || key.starts_with(&format!("{}.", k.name)));
                tried.insert(name.unwrap().name);
            } else if new == old {
                assert_eq!(verdict, Ok(vec![]), "{key}");
            } else {
                assert_eq!(verdict.unwrap_err().key, *key);
                refused += 1;
            }
        }
        // Each name was tried at least once.
        assert_eq!(tried.len(), Reloadable::KEYS.len(), "{tried:?}");
        assert!(refused > 10, "{refused} keys refused");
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
