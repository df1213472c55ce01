//! The licence a user may take rhcd under: the files exist, say what they
//! are, and Cargo.toml names the same terms.

use crate::common::repo_file;

#[test]
fn licence_files_exist_and_cargo_toml_names_them() {
    let mit = std::fs::read_to_string(repo_file("LICENSE-MIT")).expect("LICENSE-MIT");
    assert!(mit.contains("Permission is hereby granted, free of charge"));
    assert!(mit.starts_with("Copyright (c)"));
    let apache = std::fs::read_to_string(repo_file("LICENSE-APACHE")).expect("LICENSE-APACHE");
    assert!(apache.contains("Apache License"));
    assert!(apache.contains("Version 2.0, January 2004"));
    let manifest = std::fs::read_to_string(repo_file("Cargo.toml")).unwrap();
    let package: toml::Table = manifest.parse().unwrap();
    assert_eq!(
        package["package"]["license"].as_str(),
        Some("MIT OR Apache-2.0")
    );
    let readme = std::fs::read_to_string(repo_file("README.md")).unwrap();
    assert!(readme.contains("[LICENSE-MIT](LICENSE-MIT)"));
    assert!(readme.contains("[LICENSE-APACHE](LICENSE-APACHE)"));
}
