//! `rhcd new model NAME`: a crate of the user's own, NAME/, that runs
//! rhcd's commands on a model they edit, rebuilt in seconds.
//!
//! Its `src/main.rs` is `examples/kinematic_car.rs` and its `NAME.toml` is
//! `examples/kinematic_car.toml`, the very text (taken at compile time), so
//! the template is a file CI builds and runs and cannot stop compiling
//! unnoticed. Its `Cargo.lock` is rhcd's, so the new crate starts from the
//! versions rhcd was built and tested with. The crate is written into a
//! hidden directory beside NAME/ and renamed into place at the end: a
//! failure leaves nothing half-written.

mod name;

pub use name::BadName;
use std::path::{Path, PathBuf};

/// The model's source, written as NAME/src/main.rs.
pub const MAIN_RS: &str = include_str!("../../../examples/kinematic_car.rs");
/// Its config, written as NAME/NAME.toml.
pub const CONFIG: &str = include_str!("../../../examples/kinematic_car.toml");
const CARGO_TOML: &str = include_str!("Cargo.toml.in");
const CARGO_LOCK: &str = include_str!("../../../Cargo.lock");

/// Why no crate was written.
#[derive(Debug, thiserror::Error)]
pub enum NewModelError {
    /// NAME cannot name a crate.
    #[error(transparent)]
    BadName(#[from] BadName),
    /// `--dir` names no directory (it is not created: a typo would make one).
    #[error("{} is not a directory to write NAME/ in", .0.display())]
    NoDir(PathBuf),
    /// NAME/ is there already; nothing of it is touched.
    #[error("{} already exists: rhcd new model writes a new directory only", .0.display())]
    Exists(PathBuf),
    /// A file or directory could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// What could not be written.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// Where the new crate takes rhcd from.
#[derive(Clone, Debug, PartialEq)]
pub enum RhcdSource {
    /// A checkout, by path.
    Path(PathBuf),
    /// crates.io, by version.
    Version(&'static str),
}

impl RhcdSource {
    /// The source of the running binary: the checkout it was built from
    /// (`CARGO_MANIFEST_DIR` at compile time), if that is still there and
    /// is not cargo's unpacked copy of a published rhcd (`cargo install
    /// rhcd` builds in `~/.cargo/registry/src/`), else its version.
    pub fn of_this_build() -> Self {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
        let published = dir.components().any(|c| c.as_os_str() == "registry");
        if !published && dir.join("Cargo.toml").is_file() {
            Self::Path(dir.to_path_buf())
        } else {
            Self::Version(env!("CARGO_PKG_VERSION"))
        }
    }

    /// The value of `rhcd =` in `[dependencies]`.
    fn dependency(&self) -> String {
        match self {
            Self::Path(p) => {
                let path = toml::Value::String(p.to_string_lossy().into_owned());
                format!("{{ path = {path} }}")
            }
            Self::Version(v) => toml::Value::String((*v).to_string()).to_string(),
        }
    }
}

/// The files of crate `name`, each with its path inside NAME/.
pub fn files(name: &str, rhcd: &RhcdSource) -> Vec<(PathBuf, String)> {
    let cargo_toml = CARGO_TOML
        .replace("{name}", name)
        .replace("{version}", env!("CARGO_PKG_VERSION"))
        // Last: a path may hold anything, braces too.
        .replace("{rhcd}", &rhcd.dependency());
    vec![
        ("Cargo.toml".into(), cargo_toml),
        ("Cargo.lock".into(), CARGO_LOCK.to_string()),
        (Path::new("src").join("main.rs"), MAIN_RS.to_string()),
        (format!("{name}.toml").into(), CONFIG.to_string()),
    ]
}

/// Writes crate `name` as `dir/name/` and returns that path; refuses a
/// name cargo would refuse, a `dir` that is no directory and a `dir/name`
/// that exists.
pub fn write(dir: &Path, name: &str, rhcd: &RhcdSource) -> Result<PathBuf, NewModelError> {
    name::check(name)?;
    if !dir.is_dir() {
        return Err(NewModelError::NoDir(dir.to_path_buf()));
    }
    let dest = dir.join(name);
    if dest.symlink_metadata().is_ok() {
        return Err(NewModelError::Exists(dest));
    }
    // Beside the destination, so that the rename stays on one filesystem.
    let tmp = dir.join(format!(".{name}.rhcd-new-{}", std::process::id()));
    let result = fill(&tmp, &files(name, rhcd)).and_then(|()| {
        // rename(2) would replace an empty directory made since the check
        // above; a non-empty one makes it fail, and is reported as there.
        std::fs::rename(&tmp, &dest).map_err(|source| match dest.exists() {
            true => NewModelError::Exists(dest.clone()),
            false => NewModelError::Write {
                path: dest.clone(),
                source,
            },
        })
    });
    if result.is_err() {
        // Best effort: what is left is a hidden directory, never NAME/.
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result.map(|()| dest)
}

fn fill(root: &Path, files: &[(PathBuf, String)]) -> Result<(), NewModelError> {
    let write_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| NewModelError::Write { path, source }
    };
    std::fs::create_dir(root).map_err(write_err(root))?;
    for (rel, text) in files {
        let path = root.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(write_err(parent))?;
        }
        std::fs::write(&path, text).map_err(write_err(&path))?;
    }
    Ok(())
}

/// What to do next, printed after the crate is written.
pub fn next_steps(dest: &Path, name: &str) -> String {
    format!(
        "wrote {dest}/: Cargo.toml, src/main.rs (the model: a car to edit), {name}.toml\n\
         \n    cd {dest}\n    cargo run --release -- simulate --config {name}.toml\n\n\
         The first build compiles rhcd and its dependencies (minutes); a rebuild\n\
         after an edit of src/main.rs takes seconds. docs/own-model.md says what\n\
         a model declares.\n",
        dest = dest.display()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cargo_toml_names_the_crate_and_takes_rhcd_from_a_path_with_quotes_escaped() {
        let rhcd = RhcdSource::Path(PathBuf::from("/home/a \"b\"/rhcd"));
        let files = files("my-car", &rhcd);
        let text = &files[0].1;
        let doc: toml::Table = toml::from_str(text).unwrap();
        assert_eq!(doc["package"]["name"].as_str(), Some("my-car"));
        let dep = &doc["dependencies"]["rhcd"];
        assert_eq!(dep["path"].as_str(), Some("/home/a \"b\"/rhcd"));
        let paths: Vec<_> = files.iter().map(|f| f.0.clone()).collect();
        assert!(paths.contains(&PathBuf::from("my-car.toml")), "{paths:?}");
        let published = super::files("car", &RhcdSource::Version("1.2.3"));
        let doc: toml::Table = toml::from_str(&published[0].1).unwrap();
        assert_eq!(doc["dependencies"]["rhcd"].as_str(), Some("1.2.3"));
    }
}
