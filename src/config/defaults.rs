//! Every default of the configuration file as docs/configuration.md's key
//! table writes it, taken from the key declarations ([`super::keys`]); a test
//! compares the two.

use super::catalogue;
use super::keys::{self, Fill};

/// (key, default) for every key that has a default (a value, or what
/// validation chooses it by), in the key table's order.
pub fn table() -> Vec<(&'static str, String)> {
    catalogue::all()
        .filter_map(|k| {
            let fill = k.fill();
            matches!(fill, Fill::Value(..) | Fill::Chosen(_))
                .then(|| (k.name(), keys::default_cell(&fill)))
        })
        .collect()
}
