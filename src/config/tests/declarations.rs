//! The key declarations against what the code does: serde accepts exactly
//! the declared keys, fills in the declared defaults and requires the
//! declared required keys; the kind names are the enums'; the key table of
//! docs/configuration.md is the declarations'.

use super::super::raw::{RawDisturbance, RawModel, RawPlant, RawTerminal};
use super::super::{catalogue, keys, kinds};
use super::samples::{self, Variant, dotted, filled, raw, remove};
use super::*;
use crate::control::Strategy;
use std::collections::BTreeSet;

/// The kind in effect for `key` in `v`'s document: that of the longest
/// kinded table holding it.
fn kind_of(v: &Variant, key: &str) -> Option<String> {
    let doc = dotted(&v.doc);
    samples::kinded()
        .iter()
        .filter(|(t, _)| key.starts_with(&format!("{t}.")))
        .max_by_key(|(t, _)| t.len())
        .and_then(|(t, _)| doc.get(&format!("{t}.kind"))?.as_str().map(str::to_string))
}

#[test]
fn serde_accepts_exactly_the_declared_keys_with_their_types() {
    let declared: BTreeSet<&str> = catalogue::all().map(|k| k.name()).collect();
    assert_eq!(
        declared.len(),
        catalogue::all().count(),
        "a key declared twice"
    );
    let mut accepted = BTreeSet::new();
    for v in samples::variants() {
        let raw = raw(&v.doc).unwrap();
        let written = dotted(&v.doc);
        let filled = filled(&raw);
        for (key, value) in &filled {
            let decl = catalogue::find(key)
                .unwrap_or_else(|| panic!("{key} is accepted but not declared"));
            assert!(
                decl.admits(value),
                "{key} = {value}: not of its declared type"
            );
            accepted.insert(key.clone());
        }
        // Each key written is read back: serde took it, not a default.
        for (key, value) in &written {
            assert_eq!(
                filled.get(key),
                Some(value),
                "{key} ({} {})",
                v.table,
                v.kind
            );
        }
    }
    let accepted: BTreeSet<&str> = accepted.iter().map(String::as_str).collect();
    assert_eq!(accepted, declared);
}

#[test]
fn serde_fills_in_the_declared_defaults_and_requires_the_required_keys() {
    let mut checked = BTreeSet::new();
    for v in samples::variants() {
        for key in dotted(&v.doc).keys() {
            let decl = catalogue::find(key).unwrap();
            let kind = kind_of(&v, key);
            let mut doc = v.doc.clone();
            let leaf = key.rsplit('.').next().unwrap();
            if leaf == "kind" && matches!(decl.fill(), keys::Fill::Value(..)) {
                // A kind takes its default when its whole table is absent.
                remove(&mut doc, key.trim_end_matches(".kind"));
            } else {
                remove(&mut doc, key);
            }
            let result = raw(&doc);
            let missing = format!("missing field `{leaf}`");
            match decl.fill() {
                keys::Fill::Required => {
                    assert!(result.unwrap_err().to_string().contains(&missing), "{key}")
                }
                keys::Fill::RequiredFor(only) => {
                    let kind = kind.as_deref().unwrap_or_default();
                    assert!(only.contains(&kind), "{key} is not only {only:?}'s");
                    assert!(result.unwrap_err().to_string().contains(&missing), "{key}");
                }
                keys::Fill::Unset | keys::Fill::Chosen(_) => {
                    let raw = result.unwrap_or_else(|e| panic!("{key}: {e}"));
                    assert_eq!(filled(&raw).get(key), None, "{key}");
                }
                keys::Fill::Value(Some(only), _) if kind.as_deref() != Some(only) => {
                    assert!(result.unwrap_err().to_string().contains(&missing), "{key}");
                }
                keys::Fill::Value(_, value) => {
                    let raw = result.unwrap_or_else(|e| panic!("{key}: {e}"));
                    assert_eq!(filled(&raw).get(key), Some(&value), "{key}");
                }
            }
            checked.insert(key.clone());
        }
    }
    assert_eq!(checked.len(), catalogue::all().count());
}

#[test]
fn kind_names_are_the_enums() {
    assert_eq!(
        kinds::names::<RawModel>(),
        ["double_integrator", "unicycle"]
    );
    assert_eq!(
        kinds::names::<RawPlant>(),
        ["double_integrator", "unicycle", "external", "ros2"]
    );
    assert_eq!(
        kinds::names::<RawDisturbance>(),
        ["none", "paper", "constant", "sine", "gust"]
    );
    assert_eq!(
        kinds::names::<RawTerminal>(),
        ["chen_allgower", "care", "lqr", "matrix"]
    );
    let strategies: Vec<&str> = Strategy::ALL.iter().map(|s| s.name()).collect();
    assert_eq!(kinds::names::<Strategy>(), strategies);
    assert_eq!(kinds::default_name::<RawModel>(), "double_integrator");
    assert_eq!(kinds::default_name::<RawDisturbance>(), "none");
    refused(
        edited("kind = \"double_integrator\"", "kind = \"boat\""),
        // The paper's kinds, then every model known by name.
        &[
            "unknown plant (expected double_integrator, unicycle, external, ros2, cartpole",
            "kinematic_unicycle",
        ],
    );
    refused(
        with("[disturbance]\nkind = \"hurricane\""),
        &["unknown disturbance (expected none, paper, constant, sine or gust)"],
    );
}

#[test]
fn the_configuration_pages_key_table_is_the_declared_one() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/configuration.md");
    let page = std::fs::read_to_string(path).unwrap();
    let start = page.find("| key | meaning | default |").unwrap();
    let table: String = page[start..]
        .lines()
        .take_while(|l| l.starts_with('|'))
        .map(|l| format!("{l}\n"))
        .collect();
    let declared = catalogue::key_table();
    assert!(
        table == declared,
        "docs/configuration.md's key table differs from the declarations; it should read:\n{declared}"
    );
}
