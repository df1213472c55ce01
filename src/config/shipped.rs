//! The configurations shipped in the repository's `config/` directory,
//! compiled into the binary: a command with an obvious scenario runs it
//! from any directory without a file, and `rhcd config show` writes one out
//! to start a file from. A shipped config is named by its file stem
//! (`soak` is config/soak.toml); its text is the file's, byte for byte.

use super::{Config, ConfigError, raw::Overrides};

/// One shipped configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shipped {
    /// The file stem: `paper` for config/paper.toml.
    pub name: &'static str,
    /// The file's text.
    pub text: &'static str,
}

/// The other files of `config/` the shipped configurations name (a
/// trajectory), by file name.
pub const FILES: [(&str, &str); 1] = [(
    "figure_eight.csv",
    include_str!("../../config/figure_eight.csv"),
)];

/// Every shipped configuration, by name.
pub const ALL: [Shipped; 13] = [
    shipped("cartpole", include_str!("../../config/cartpole.toml")),
    shipped("external", include_str!("../../config/external.toml")),
    shipped(
        "figure_eight",
        include_str!("../../config/figure_eight.toml"),
    ),
    shipped(
        "kinematic_unicycle",
        include_str!("../../config/kinematic_unicycle.toml"),
    ),
    shipped(
        "minimal_robot",
        include_str!("../../config/minimal_robot.toml"),
    ),
    shipped("paper", include_str!("../../config/paper.toml")),
    shipped("ros2", include_str!("../../config/ros2.toml")),
    shipped(
        "ros2_cartpole",
        include_str!("../../config/ros2_cartpole.toml"),
    ),
    shipped(
        "ros2_kinematic",
        include_str!("../../config/ros2_kinematic.toml"),
    ),
    shipped("soak", include_str!("../../config/soak.toml")),
    shipped("unicycle", include_str!("../../config/unicycle.toml")),
    shipped(
        "unicycle-constrained",
        include_str!("../../config/unicycle-constrained.toml"),
    ),
    shipped(
        "unicycle-nonlinear",
        include_str!("../../config/unicycle-nonlinear.toml"),
    ),
];

const fn shipped(name: &'static str, text: &'static str) -> Shipped {
    Shipped { name, text }
}

/// A name that is not one of [`ALL`]; the message lists the known ones.
#[derive(Debug, thiserror::Error)]
#[error(
    "no shipped config is named {name:?}{}; the shipped configs are: {}",
    super::suggest::closest(name, names()).map_or(String::new(), |n| format!(" (did you mean {n:?}?)")),
    names().join(", ")
)]
pub struct UnknownName {
    /// The name asked for.
    pub name: String,
}

/// The shipped configuration called `name`.
pub fn get(name: &str) -> Result<&'static Shipped, UnknownName> {
    ALL.iter()
        .find(|s| s.name == name)
        .ok_or_else(|| UnknownName { name: name.into() })
}

/// The names of [`ALL`], in its order.
pub fn names() -> Vec<&'static str> {
    ALL.iter().map(|s| s.name).collect()
}

impl Shipped {
    /// What the file says it is, in one line: its leading comment up to the
    /// first `: ` (every shipped file opens with a title so ended), else its
    /// first line.
    pub fn description(&self) -> String {
        let comment: Vec<&str> = self
            .text
            .lines()
            .map_while(|l| l.strip_prefix('#'))
            .map(str::trim)
            .collect();
        match comment.join(" ").split_once(": ") {
            Some((title, _)) => title.to_string(),
            None => comment.first().unwrap_or(&"").to_string(),
        }
    }

    /// Parses and validates the text, `overrides` applied; messages name it
    /// `embedded <name>.toml`.
    pub fn load(&self, overrides: &Overrides) -> Result<Config, ConfigError> {
        Config::parse_beside(
            self.text,
            &format!("embedded {}.toml", self.name),
            overrides,
            &FILES,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    #[test]
    fn every_file_in_config_is_shipped_with_its_exact_text() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config");
        let mut stems = BTreeSet::new();
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
                let shipped = get(&stem).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                assert_eq!(shipped.text, std::fs::read_to_string(&path).unwrap());
                stems.insert(stem);
            }
        }
        let names: BTreeSet<String> = names().into_iter().map(String::from).collect();
        assert_eq!(stems, names, "config/ and the shipped table differ");
    }

    #[test]
    fn every_shipped_config_validates_and_builds() {
        for s in &ALL {
            let cfg = s
                .load(&Overrides::default())
                .unwrap_or_else(|e| panic!("{}: {e}", s.name));
            // The whole controller and plant, as every command builds them.
            struct Build;
            impl crate::assemble::Driver for Build {
                type Output = ();
                fn drive_builtin(self, cfg: &Config) -> Result<(), crate::assemble::AssembleError> {
                    crate::assemble::builtin_parts(cfg, self)
                }
                fn drive<const NX: usize, const NU: usize>(
                    self,
                    _: &Config,
                    _: crate::assemble::Parts<NX, NU>,
                ) {
                }
            }
            crate::assemble::with_parts(&cfg, Build).unwrap_or_else(|e| panic!("{}: {e}", s.name));
        }
    }

    #[test]
    fn every_shipped_config_says_what_it_is_in_one_short_line() {
        for s in &ALL {
            let d = s.description();
            assert!(
                (10..=90).contains(&d.len()) && !d.contains('\n'),
                "{}: {d:?}",
                s.name
            );
        }
        assert_eq!(
            get("soak").unwrap().description(),
            "Long-running scenario for the daemon"
        );
        assert_eq!(
            get("unicycle").unwrap().description(),
            "The paper's Section VI example with the full unicycle as the plant (eqs. 18-19)"
        );
    }

    #[test]
    fn an_unknown_name_is_refused_with_the_known_ones() {
        let e = get("paper.toml").unwrap_err().to_string();
        assert!(
            e.contains("\"paper.toml\" (did you mean \"paper\"?)"),
            "{e}"
        );
        for name in names() {
            assert!(e.contains(name), "{e}");
        }
        let e = get("sok").unwrap_err().to_string();
        assert!(e.contains("\"sok\" (did you mean \"soak\"?); "), "{e}");
        let e = get("zzz").unwrap_err().to_string();
        assert!(!e.contains("did you mean"), "{e}");
    }
}
