//! Which configuration a command runs, and `rhcd config`.
//!
//! The rule is one sentence: `--config` is always a path, and a command
//! without it runs its shipped default (`figures` and `simulate` the paper,
//! `solve` the constrained unicycle, `run` the soak schedule, `plant` the
//! robot of `external`). A shipped name given to `--config` is a file that
//! does not exist; the message says how to write the shipped one out.

use super::print;
use crate::config::shipped::{self, Shipped, UnknownName};
use crate::config::{Config, ConfigError, LoadedFile, raw::Overrides};
use std::fmt;
use std::path::{Path, PathBuf};

/// The shipped config each command runs without `--config`; each
/// command's `--config` help names its own.
pub(super) mod default {
    /// `rhcd simulate`: the paper's example.
    pub const SIMULATE: &str = "paper";
    /// `rhcd figures`: the paper's example, whose figures these are.
    pub const FIGURES: &str = "paper";
    /// `rhcd solve`: the unicycle with input bounds, where one solve has
    /// iterations to count and bounds to meet.
    pub const SOLVE: &str = "unicycle-constrained";
    /// `rhcd run`: the soak schedule, which keeps the controller working.
    pub const RUN: &str = "soak";
    /// `rhcd plant`: the robot side of `external`'s link.
    pub const PLANT: &str = "external";
}

/// Where a command's configuration comes from.
pub(super) enum Source {
    /// The file `--config` names.
    File(PathBuf),
    /// A shipped config, compiled in.
    Shipped(&'static Shipped),
}

impl Source {
    /// The file `config`, or the shipped `default` without one.
    pub(super) fn new(config: Option<PathBuf>, default: &str) -> Self {
        match config {
            Some(path) => Self::File(path),
            None => Self::Shipped(shipped::get(default).expect("a command's default is shipped")),
        }
    }

    /// Reads (when a file), parses and validates the configuration.
    pub(super) fn load(&self, overrides: &Overrides) -> Result<Config, ConfigError> {
        self.load_file(overrides).map(|(cfg, _)| cfg)
    }

    /// [`Source::load`], with the file as loaded (None for a shipped
    /// config: there is no file for a reload to read again).
    pub(super) fn load_file(
        &self,
        overrides: &Overrides,
    ) -> Result<(Config, Option<LoadedFile>), ConfigError> {
        match self {
            Self::File(path) => Config::load_file(path, overrides)
                .map(|(cfg, file)| (cfg, Some(file)))
                .map_err(|e| missing_shipped(path, e)),
            Self::Shipped(s) => Ok((s.load(overrides)?, None)),
        }
    }
}

impl fmt::Display for Source {
    /// As the daemon's start-up line shows it: the path, or `embedded
    /// "soak"`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::File(path) => write!(f, "{}", path.display()),
            Self::Shipped(s) => write!(f, "embedded {:?}", s.name),
        }
    }
}

/// `e`, or, when `path` does not exist but names a shipped config
/// (`soak`, `config/soak.toml` outside the repository), a refusal that says
/// how to get that one.
fn missing_shipped(path: &Path, e: ConfigError) -> ConfigError {
    let ConfigError::Read { source, .. } = &e else {
        return e;
    };
    let toml_or_bare = path.extension().is_none_or(|x| x == "toml");
    let name = path.file_stem().and_then(|s| s.to_str());
    match name.filter(|_| toml_or_bare).map(shipped::get) {
        Some(Ok(s)) if source.kind() == std::io::ErrorKind::NotFound => ConfigError::Invalid {
            key: "--config".into(),
            value: path.display().to_string(),
            reason: format!(
                "no such file; the shipped {0:?} is built in (`rhcd config show {0} > {0}.toml` writes it out)",
                s.name
            ),
        },
        _ => e,
    }
}

/// `rhcd config`: the shipped configurations.
#[derive(clap::Subcommand)]
pub(super) enum ConfigCommand {
    /// List the shipped configs, one a line: name and what it is.
    List,
    /// Print a shipped config exactly as shipped, to start a file from
    /// (`rhcd config show soak > my.toml`).
    Show {
        /// Its name, as `rhcd config list` shows it.
        name: String,
    },
}

/// Runs `rhcd config …`.
pub(super) fn config(command: &ConfigCommand) -> anyhow::Result<()> {
    match command {
        ConfigCommand::List => print(&list()),
        ConfigCommand::Show { name } => print(shown(name)?),
    }
}

/// The text `rhcd config show NAME` prints: a shipped config, or a file one
/// names (`figure_eight.csv`), so that a config written out runs beside it.
fn shown(name: &str) -> Result<&'static str, UnknownName> {
    match shipped::FILES.iter().find(|(file, _)| *file == name) {
        Some((_, text)) => Ok(text),
        None => Ok(shipped::get(name)?.text),
    }
}

/// The names and descriptions, aligned.
fn list() -> String {
    let width = shipped::names().iter().map(|n| n.len()).max().unwrap_or(0);
    shipped::ALL
        .iter()
        .map(|s| format!("{:width$}  {}\n", s.name, s.description()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_file_named_like_a_shipped_config_says_how_to_get_it() {
        for path in [
            "nowhere/soak",
            "nowhere/config/soak.toml",
            "/nowhere/soak.toml",
        ] {
            let e = Source::File(path.into())
                .load(&Overrides::default())
                .unwrap_err()
                .to_string();
            assert!(e.contains("rhcd config show soak > soak.toml"), "{e}");
        }
        let e = Source::File("/nowhere/mine.toml".into())
            .load(&Overrides::default())
            .unwrap_err();
        assert!(matches!(e, ConfigError::Read { .. }), "{e}");
    }

    #[test]
    fn a_shipped_source_has_no_file_and_says_it_is_embedded() {
        let source = Source::new(None, default::RUN);
        let (_, file) = source.load_file(&Overrides::default()).unwrap();
        assert!(file.is_none());
        assert_eq!(source.to_string(), "embedded \"soak\"");
    }

    #[test]
    fn a_file_a_shipped_config_names_is_shown_by_its_name() {
        let csv = shown("figure_eight.csv").unwrap();
        assert_eq!(csv, include_str!("../../config/figure_eight.csv"));
        assert!(
            shown("figure_eight")
                .unwrap()
                .contains("\"figure_eight.csv\"")
        );
        assert!(shown("figure_eight.tsv").is_err());
    }

    #[test]
    fn the_list_has_one_line_per_shipped_config() {
        let text = list();
        assert_eq!(text.lines().count(), shipped::ALL.len());
        for (line, s) in text.lines().zip(&shipped::ALL) {
            assert!(line.starts_with(s.name), "{line}");
        }
    }
}
