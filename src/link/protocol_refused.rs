//! Why a datagram is refused: each check of the protocol page, in one line.

use super::VERSION;

/// Why a datagram was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Refused {
    /// Too short for a header, or not the length its header implies.
    #[error("{got} bytes, expected {expected}")]
    Size {
        /// Bytes received.
        got: usize,
        /// Bytes of this kind of datagram for this model.
        expected: usize,
    },
    /// The header's reserved bytes (12 to 15) are not zero.
    #[error("reserved bytes 12..16 are {0:#010x}, must be 0")]
    Reserved(u32),
    /// The first four bytes are not the kind's magic.
    #[error("bad magic")]
    Magic,
    /// Another protocol version.
    #[error("protocol version {0}; this end speaks version {VERSION} only (docs/protocol.md)")]
    Version(u16),
    /// A flag this version does not define is set.
    #[error("undefined flags {0:#06x}")]
    Flags(u16),
    /// Another model: its identity is not this end's `model.kind`'s.
    #[error("model id {got:#018x}, expected {expected:#018x} (another model.kind)")]
    Model {
        /// The datagram's model id.
        got: u64,
        /// This end's.
        expected: u64,
    },
    /// Another model's dimensions.
    #[error("a model of {n} states and {m} inputs, expected {en} and {em}")]
    Dimensions {
        /// The datagram's n.
        n: u16,
        /// The datagram's m.
        m: u16,
        /// This end's n.
        en: u16,
        /// This end's m.
        em: u16,
    },
    /// No MAC, but this end has a key (`link.key_file`).
    #[error("no MAC, but link.key_file is set")]
    Unsigned,
    /// A MAC, but this end has no key.
    #[error("a MAC, but link.key_file is not set here")]
    Signed,
    /// The MAC does not match: another key, or altered bytes.
    #[error("wrong MAC (another key, or altered bytes)")]
    Mac,
    /// A session id of 0.
    #[error("session id 0")]
    Session,
    /// A number is NaN or infinite.
    #[error("a non-finite number")]
    NonFinite,
}
