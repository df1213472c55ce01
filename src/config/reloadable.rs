//! What a reload may change while the controller runs, declared once.
//!
//! [`Reloadable`] is that part of a [`Config`]: the reload check masks it out
//! to tell whether anything else changed ([`Config::with_reloadable`]), the
//! daemon destructures it to hand each changed value to the thread it
//! concerns, and [`Reloadable::KEYS`] names the file's keys behind it. Both
//! conversions list every field without `..`, so a field added here does not
//! compile until the check and the apply handle it; a unit test of the reload
//! check ties the key names to the fields.

use super::{Config, FaultSpec};
use crate::control::{Reference, SafetyConfig};

/// The part of a [`Config`] a reload may change; the rest needs a restart.
#[derive(Clone, Debug, PartialEq)]
pub struct Reloadable {
    /// The set points (`reference.*`).
    pub reference: Reference,
    /// Seconds between periodic summaries (`report.summary_interval`).
    pub summary_interval: f64,
    /// The log filter (`report.log_level`).
    pub log_level: String,
    /// Injected faults (`faults.*`).
    pub faults: FaultSpec,
    /// The fast loop's safe state (`safety.*`).
    pub safety: SafetyConfig,
}

/// A key of the file behind a [`Reloadable`] field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReloadableKey {
    /// The dotted key.
    pub name: &'static str,
    /// It is a table: every key inside it may change.
    pub table: bool,
}

impl Reloadable {
    /// The keys (and tables) of the file that [`Reloadable`]'s fields come from.
    pub const KEYS: [ReloadableKey; 5] = [
        ReloadableKey {
            name: "reference",
            table: true,
        },
        ReloadableKey {
            name: "report.summary_interval",
            table: false,
        },
        ReloadableKey {
            name: "report.log_level",
            table: false,
        },
        ReloadableKey {
            name: "faults",
            table: true,
        },
        ReloadableKey {
            name: "safety",
            table: true,
        },
    ];

    /// True when the dotted `key` is, or is inside, one of [`Reloadable::KEYS`].
    pub fn covers(key: &str) -> bool {
        Self::KEYS.iter().any(|r| {
            key == r.name
                || key
                    .strip_prefix(r.name)
                    .is_some_and(|rest| rest.starts_with('.'))
        })
    }

    /// The keys for a message: `reference.*, report.summary_interval, … and safety.*`.
    pub fn described() -> String {
        let names: Vec<String> = Self::KEYS
            .iter()
            .map(|k| {
                if k.table {
                    format!("{}.*", k.name)
                } else {
                    k.name.to_string()
                }
            })
            .collect();
        match names.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
            None => String::new(),
        }
    }
}

impl Config {
    /// The part a reload may change.
    pub fn reloadable(&self) -> Reloadable {
        Reloadable {
            reference: self.reference,
            summary_interval: self.summary_interval,
            log_level: self.log_level.clone(),
            faults: self.faults,
            safety: self.safety,
        }
    }

    /// The same configuration with `live` as the part a reload may change.
    pub fn with_reloadable(&self, live: Reloadable) -> Self {
        let Reloadable {
            reference,
            summary_interval,
            log_level,
            faults,
            safety,
        } = live;
        Self {
            reference,
            summary_interval,
            log_level,
            faults,
            safety,
            ..self.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_cover_their_tables_and_nothing_beside_them() {
        assert!(Reloadable::covers("reference"));
        assert!(Reloadable::covers("reference.dwell"));
        assert!(Reloadable::covers("safety.max_state"));
        assert!(Reloadable::covers("report.log_level"));
        assert!(!Reloadable::covers("report"));
        assert!(!Reloadable::covers("report.log_levels"));
        assert!(!Reloadable::covers("faultsx.seed"));
        assert!(!Reloadable::covers("ocp.horizon"));
        assert_eq!(
            Reloadable::described(),
            "reference.*, report.summary_interval, report.log_level, faults.* and safety.*"
        );
    }
}
