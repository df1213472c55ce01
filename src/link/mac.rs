//! The link's MAC: HMAC-SHA256 under the key of `link.key_file`, truncated
//! to its first 16 bytes, over every byte of a datagram before it. HMAC-SHA256
//! because every language has it (Python's standard library among them); 16
//! bytes because a forger gets one guess a datagram, and 2⁻¹²⁸ is enough.
//!
//! The keyed state is prepared once ([`Mac::from_key`]) and cloned for each
//! datagram: no allocation, about a microsecond for either size of datagram,
//! and only the link thread and the robot ever call it.

use hmac::{Hmac, Mac as _};
use sha2::Sha256;
use std::path::{Path, PathBuf};

/// Bytes of the MAC at the end of a signed datagram.
pub const MAC_LEN: usize = 16;
/// The shortest key accepted, bytes.
pub const MIN_KEY: usize = 16;

/// A prepared key.
#[derive(Clone)]
pub struct Mac(Hmac<Sha256>);

impl std::fmt::Debug for Mac {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Mac(..)")
    }
}

/// Why a key file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    /// It cannot be read.
    #[error("link.key_file = {path:?}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// It is not a file to take a key from (its kind, mode or size).
    #[error("link.key_file = {path:?}: {reason}")]
    Refused {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// It is too short to be a key.
    #[error("link.key_file = {path:?}: {len} bytes, a key has at least {MIN_KEY}")]
    Short {
        /// The file.
        path: PathBuf,
        /// Its length.
        len: usize,
    },
}

impl Mac {
    /// The key `key` (all its bytes).
    pub fn from_key(key: &[u8]) -> Self {
        Self(Hmac::<Sha256>::new_from_slice(key).expect("HMAC takes any key length"))
    }

    /// The key in the file at `path`: its bytes as they are, at least
    /// [`MIN_KEY`] of them, read as [`super::key::read`] does.
    pub fn from_file(path: &Path) -> Result<Self, KeyError> {
        Ok(Self::from_key(&super::key::read(path)?))
    }

    /// The MAC of `body`.
    pub fn tag(&self, body: &[u8]) -> [u8; MAC_LEN] {
        let mut h = self.0.clone();
        h.update(body);
        let full = h.finalize().into_bytes();
        full[..MAC_LEN].try_into().expect("16 of 32 bytes")
    }

    /// True when `tag` is the MAC of `body` (compared in constant time).
    pub fn verify(&self, body: &[u8], tag: &[u8]) -> bool {
        let mut h = self.0.clone();
        h.update(body);
        h.verify_truncated_left(tag).is_ok()
    }
}

#[cfg(test)]
mod tests {
    use super::Mac;

    #[test]
    fn the_tag_is_hmac_sha256_truncated_to_16_bytes() {
        // RFC 4231, test case 2: key "Jefe".
        let mac = Mac::from_key(b"Jefe");
        let tag = mac.tag(b"what do ya want for nothing?");
        let want = [
            0x5b, 0xdc, 0xc1, 0x46, 0xbf, 0x60, 0x75, 0x4e, 0x6a, 0x04, 0x24, 0x26, 0x08, 0x95,
            0x75, 0xc7,
        ];
        assert_eq!(tag, want);
        assert!(mac.verify(b"what do ya want for nothing?", &want));
        assert!(!mac.verify(b"what do ya want for nothing!", &want));
    }

    #[test]
    fn signing_and_checking_a_datagram_costs_microseconds_not_a_tick() {
        let mac = Mac::from_key(&[7u8; 32]);
        let body = [0x5au8; 96];
        let n = 20_000;
        let start = std::time::Instant::now();
        let mut ok = 0;
        for i in 0..n {
            let mut b = body;
            b[0] = i as u8;
            let tag = mac.tag(&b);
            ok += usize::from(mac.verify(&b, &tag));
        }
        let each = start.elapsed().as_secs_f64() / n as f64;
        assert_eq!(ok, n);
        println!("tag + verify of a 96-byte datagram: {:.2} µs", each * 1e6);
        assert!(each < 50e-6, "{each} s");
    }
}
