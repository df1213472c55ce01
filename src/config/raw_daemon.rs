//! The sections of the configuration file only the daemon reads: the
//! control socket, the safe state and the plant link (see [`super::raw`]).

use super::keys::{link, safety};
use serde::{Deserialize, Serialize};

/// `[service]`: the daemon as a long-running service.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawService {
    /// The control socket's path (none: no control socket).
    pub control_socket: Option<String>,
}

/// `[safety]`: when the fast loop trips into its safe state, and for how long.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawSafety {
    /// Seconds; validation turns it into round(s / tick) ticks, and more
    /// fast-loop ticks than that run without a new sample trip the safe
    /// state. Left out, validation chooses it from the state rate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_sample_age: Option<f64>,
    /// Seconds the last finite input is held in the safe state before u = 0.
    pub hold: f64,
    /// Seconds of fresh samples needed to leave the safe state.
    pub recovery: f64,
    /// The envelope of the measured state's norm.
    pub max_state: f64,
}

impl Default for RawSafety {
    fn default() -> Self {
        Self {
            max_sample_age: None,
            hold: safety::HOLD.value(),
            recovery: safety::RECOVERY.value(),
            max_state: safety::MAX_STATE.value(),
        }
    }
}

/// `[link]`: the UDP link to an external plant.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawLink {
    /// The daemon's address, `host:port`.
    pub listen: String,
    /// Source addresses whose datagrams are accepted.
    pub allow: Vec<String>,
    /// The robot-side input timeout sent with every input, seconds; left
    /// out, it follows the state rate (`runtime::link`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timeout: Option<f64>,
    /// The shared key's file, if datagrams are signed.
    pub key_file: Option<String>,
}

impl Default for RawLink {
    fn default() -> Self {
        Self {
            listen: link::LISTEN.value().into(),
            allow: link::ALLOW.value().iter().map(|a| a.to_string()).collect(),
            timeout: None,
            key_file: None,
        }
    }
}

/// `[link]` as written, or its defaults when the file has none.
pub(super) fn or_default<S: serde::Serializer>(
    link: &Option<RawLink>,
    s: S,
) -> Result<S::Ok, S::Error> {
    match link {
        Some(l) => l.serialize(s),
        None => RawLink::default().serialize(s),
    }
}
