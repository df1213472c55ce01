//! Which names `rhcd new model` takes: those cargo takes for a new package
//! and that also make a plain file name (NAME/, NAME.toml).

/// NAME cannot name the crate, and why.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{name:?} is not a valid crate name: {why}")]
pub struct BadName {
    /// The name given.
    pub name: String,
    /// What is wrong with it.
    pub why: &'static str,
}

/// Rust's keywords, strict and reserved: cargo refuses them as package
/// names since the binary's crate would bear that name.
const KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "crate",
    "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl",
    "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref",
    "return", "self", "static", "struct", "super", "trait", "true", "try", "type", "typeof",
    "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

/// Names cargo refuses or that would shadow a crate the model needs:
/// Rust's own crates, `test` (the test harness) and rhcd itself.
const TAKEN: &[&str] = &["alloc", "core", "proc_macro", "std", "test", "rhcd"];

/// Checks `name` as `cargo new` would, a little stricter: ASCII only, so
/// that it is a file name everywhere.
pub(super) fn check(name: &str) -> Result<(), BadName> {
    let bad = |why| {
        Err(BadName {
            name: name.to_string(),
            why,
        })
    };
    let Some(first) = name.chars().next() else {
        return bad("it is empty");
    };
    if name.len() > 64 {
        return bad("it is longer than 64 characters");
    }
    if !name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return bad("only ASCII letters, digits, '_' and '-' may be in it");
    }
    if !(first.is_ascii_alphabetic() || first == '_') {
        return bad("it must start with a letter or '_'");
    }
    if KEYWORDS.contains(&name) {
        return bad("it is a Rust keyword");
    }
    if TAKEN.contains(&name.replace('-', "_").as_str()) {
        return bad("it is the name of a crate the model's crate needs");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::check;

    #[test]
    fn cargos_names_pass_and_the_others_say_why_not() {
        for good in ["my_car", "robot-2", "_x", "Quad"] {
            assert_eq!(check(good), Ok(()), "{good}");
        }
        for (bad, why) in [
            ("", "empty"),
            ("2car", "start with a letter"),
            ("my car", "only ASCII"),
            ("../car", "only ASCII"),
            ("voiture_à_pédales", "only ASCII"),
            ("fn", "keyword"),
            ("std", "crate the model"),
            ("rhcd", "crate the model"),
        ] {
            let e = check(bad).unwrap_err();
            assert!(e.why.contains(why), "{bad}: {}", e.why);
            assert!(e.to_string().contains(&format!("{bad:?}")), "{e}");
        }
        assert!(check(&"a".repeat(65)).is_err());
    }
}
