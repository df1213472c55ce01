//! The pages under docs/ the README points to, against the code: the
//! configuration page's key table against the code's defaults
//! (`config::defaults::table`), key by key; the own-model page against its
//! example.

use crate::common::repo_file;
use rhcd::config::defaults;
use std::collections::BTreeMap;

/// (key, default) from docs/configuration.md's `| key | meaning | default |`
/// table (the README points to it). A
/// row may name several keys (`realtime.pin`, `fast_core`, …: the section
/// carries over) with as many defaults, or one default for all of them.
/// Rows whose default is "required…", "none" or empty name no default.
fn key_table_defaults() -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(repo_file("docs/configuration.md")).unwrap();
    let mut out = BTreeMap::new();
    let table = text
        .split("| key | meaning | default |")
        .nth(1)
        .expect("docs/configuration.md has the key table");
    for line in table.lines().skip(2) {
        if !line.starts_with('|') {
            break;
        }
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").collect();
        assert_eq!(cells.len(), 3, "{line}");
        let default = cells[2].trim();
        if default.is_empty() || default.starts_with("required") || default == "none" {
            continue;
        }
        let mut section = "";
        let keys: Vec<String> = cells[0]
            .split(", ")
            .map(|k| {
                let k = k.trim().trim_matches('`');
                match k.split_once('.') {
                    Some((s, _)) => {
                        section = s;
                        k.to_string()
                    }
                    None => format!("{section}.{k}"),
                }
            })
            .collect();
        let values: Vec<&str> = default.split(", ").collect();
        for (i, key) in keys.iter().enumerate() {
            let v = if values.len() == 1 {
                values[0]
            } else {
                values[i]
            };
            out.insert(key.clone(), v.to_string());
        }
    }
    out
}

#[test]
fn the_configuration_pages_key_table_lists_the_code_defaults() {
    let page = key_table_defaults();
    let code: BTreeMap<String, String> = defaults::table()
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
    assert_eq!(page, code);
    // The parser read the table, not an empty stretch of it.
    assert!(page.len() >= 25, "{}", page.len());
}

/// docs/own-model.md, which the README's "Your own model" points to, shows
/// the example's whole file, as it is built and run by the tests.
#[test]
fn the_own_model_page_shows_the_whole_user_model_example() {
    let readme = std::fs::read_to_string(repo_file("docs/own-model.md")).unwrap();
    let example = std::fs::read_to_string(repo_file("examples/planar_quadrotor.rs")).unwrap();
    let shown = format!("```rust\n{}\n```", example.trim_end());
    assert!(
        readme.contains(&shown),
        "docs/own-model.md must show examples/planar_quadrotor.rs verbatim"
    );
}

