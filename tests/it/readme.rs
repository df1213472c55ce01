//! The README and the pages under docs/ it points to, against the code and
//! each other: the configuration page's key table against the code's
//! defaults (`config::defaults::table`), key by key; the own-model page
//! against its example; the README's fresh-machine commands; and every
//! relative link between the pages.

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

/// The README's fresh-machine section holds exactly two commands, the main
/// job and the tests, each verbatim as an indented code line, and the README
/// stays a few screens long (its depth lives under docs/).
#[test]
fn the_readme_keeps_the_fresh_machine_commands_and_its_length() {
    let readme = std::fs::read_to_string(repo_file("README.md")).unwrap();
    let section = readme
        .split("\n## On a fresh machine\n")
        .nth(1)
        .expect("README has an \"On a fresh machine\" section");
    let section = section.split("\n## ").next().unwrap();
    for command in [
        "cargo run --release -- figures --config config/paper.toml --out-dir figures",
        "cargo test --release",
    ] {
        assert!(
            section.lines().any(|l| l == format!("    {command}")),
            "README's fresh-machine section lacks the code line `{command}`"
        );
    }
    let code: Vec<&str> = section.lines().filter(|l| l.starts_with("    ")).collect();
    assert_eq!(
        code.len(),
        2,
        "the fresh-machine section's commands: {code:?}"
    );
    let lines = readme.lines().count();
    assert!(lines <= 350, "README.md has {lines} lines");
}

/// GitHub's anchor for a heading: lower case, spaces to hyphens, letters,
/// digits, `-` and `_` kept, every other character dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .flat_map(char::to_lowercase)
        .collect()
}

/// The anchors of a markdown file's headings (outside code blocks).
fn anchors(text: &str) -> Vec<String> {
    let mut fenced = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            out.push(anchor(line.trim_start_matches('#')));
        }
    }
    out
}

/// Every relative link of the README and the docs pages, `[text](target)`,
/// names a file that exists and, with `#anchor`, a heading of that file.
#[test]
fn every_relative_link_between_the_pages_resolves() {
    let mut pages = vec![std::path::PathBuf::from("README.md")];
    for entry in std::fs::read_dir(repo_file("docs")).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if name.ends_with(".md") {
            pages.push(std::path::Path::new("docs").join(name));
        }
    }
    assert!(pages.len() >= 10, "{pages:?}");
    let mut broken = Vec::new();
    let mut checked = 0;
    for page in &pages {
        let text = std::fs::read_to_string(repo_file(page.to_str().unwrap())).unwrap();
        let dir = page.parent().unwrap();
        for target in text.split("](").skip(1).filter_map(|s| s.split_once(')')) {
            let target = target.0;
            if target.contains("://") || target.contains(' ') {
                continue;
            }
            let (file, fragment) = match target.split_once('#') {
                Some((f, a)) => (f, Some(a)),
                None => (target, None),
            };
            let path = if file.is_empty() {
                page.clone()
            } else {
                dir.join(file)
            };
            checked += 1;
            let Ok(linked) = std::fs::read_to_string(repo_file(path.to_str().unwrap())) else {
                if !repo_file(path.to_str().unwrap()).exists() {
                    broken.push(format!("{}: {target}", page.display()));
                }
                continue;
            };
            if let Some(fragment) = fragment
                && !anchors(&linked).iter().any(|a| a == fragment)
            {
                broken.push(format!("{}: {target}", page.display()));
            }
        }
    }
    assert!(broken.is_empty(), "broken links: {broken:#?}");
    assert!(checked >= 50, "only {checked} links found");
}
