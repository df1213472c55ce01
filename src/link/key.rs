//! The key file (`link.key_file`), read with the config file's care and
//! read again on reload.
//!
//! It is opened without blocking and read only if it is a regular file as
//! opened (a FIFO would hold start-up, and the first SIGTERM with it; a
//! device such as /dev/zero would be read until memory runs out), at most
//! [`MAX_KEY`] + 1 bytes. A key that others than its owner may read or
//! write (mode bits in 0o077) is refused: a key anyone on the host can read
//! signs nothing. On reload the daemon reads it again ([`KeySlot`]); new
//! bytes are a new key for the link thread, named `link.key_file` in the
//! reload's `changed`.

use super::mac::{KeyError, MIN_KEY, Mac};
use parking_lot::Mutex;
use sha2::{Digest, Sha256};
use std::io::Read;
use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

/// The longest key file read, bytes.
pub const MAX_KEY: u64 = 4096;

/// The key in the file at `path`: its bytes as they are, [`MIN_KEY`] to
/// [`MAX_KEY`] of them, from a regular file only its owner may read.
pub fn read(path: &Path) -> Result<Vec<u8>, KeyError> {
    let refused = |reason: String| KeyError::Refused {
        path: path.to_owned(),
        reason,
    };
    let read_err = |source| KeyError::Read {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
        .open(path)
        .map_err(read_err)?;
    let meta = file.metadata().map_err(read_err)?;
    if !meta.is_file() {
        return Err(refused(
            "not a regular file (a FIFO, a device or a directory is not read)".into(),
        ));
    }
    let mode = meta.permissions().mode() & 0o777;
    if mode & 0o077 != 0 {
        return Err(refused(format!(
            "mode {mode:04o}: others than its owner may read or write it; chmod 600 it"
        )));
    }
    let too_large = |len: u64| refused(format!("{len} bytes, a key file has at most {MAX_KEY}"));
    if meta.len() > MAX_KEY {
        return Err(too_large(meta.len()));
    }
    let mut key = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_KEY + 1)
        .read_to_end(&mut key)
        .map_err(read_err)?;
    if key.len() as u64 > MAX_KEY {
        return Err(too_large(key.len() as u64));
    }
    if key.len() < MIN_KEY {
        return Err(KeyError::Short {
            path: path.to_owned(),
            len: key.len(),
        });
    }
    Ok(key)
}

/// A key read again, not yet in use.
pub struct FreshKey {
    digest: [u8; 32],
    mac: Mac,
}

/// The daemon's key file and the key in use, between the control socket
/// (which reads it again on reload) and the link thread (which takes a new
/// key between two sends, never waiting for it).
pub struct KeySlot {
    path: PathBuf,
    /// The digest of the key in use, and a new key not yet taken.
    state: Mutex<([u8; 32], Option<Mac>)>,
}

impl KeySlot {
    /// The key of the file at `path`, and its slot.
    pub fn open(path: &Path) -> Result<(Self, Mac), KeyError> {
        let key = read(path)?;
        let slot = Self {
            path: path.to_owned(),
            state: Mutex::new((Sha256::digest(&key).into(), None)),
        };
        Ok((slot, Mac::from_key(&key)))
    }

    /// Reads the file again: None when its bytes are the key in use.
    pub fn read_again(&self) -> Result<Option<FreshKey>, KeyError> {
        let key = read(&self.path)?;
        let digest: [u8; 32] = Sha256::digest(&key).into();
        if digest == self.state.lock().0 {
            return Ok(None);
        }
        Ok(Some(FreshKey {
            digest,
            mac: Mac::from_key(&key),
        }))
    }

    /// Puts `key` in use: the link thread takes it at its next look.
    pub fn install(&self, key: FreshKey) {
        *self.state.lock() = (key.digest, Some(key.mac));
    }

    /// A new key, if one was installed since the last look (None too when
    /// the slot is busy: the next look takes it).
    pub fn take(&self) -> Option<Mac> {
        self.state.try_lock()?.1.take()
    }
}

#[cfg(test)]
mod tests {
    use super::{KeySlot, read};
    use crate::link::mac::KeyError;
    use std::os::unix::fs::PermissionsExt;
    use std::path::PathBuf;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rhcd-key-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn key_file(dir: &std::path::Path, bytes: &[u8], mode: u32) -> PathBuf {
        let path = dir.join("link.key");
        std::fs::write(&path, bytes).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode)).unwrap();
        path
    }

    fn refusal(e: KeyError) -> String {
        match e {
            KeyError::Refused { reason, .. } => reason,
            other => panic!("{other}"),
        }
    }

    #[test]
    fn a_fifo_or_a_device_is_refused_at_once_not_read() {
        let dir = scratch("fifo");
        let fifo = dir.join("link.key");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let start = std::time::Instant::now();
        assert!(refusal(read(&fifo).unwrap_err()).starts_with("not a regular file"));
        assert!(
            start.elapsed().as_secs_f64() < 1.0,
            "it waited for a writer"
        );
        let zero = read("/dev/zero".as_ref()).unwrap_err();
        assert!(refusal(zero).starts_with("not a regular file"));
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn a_key_others_may_read_or_one_too_large_is_refused_and_says_why() {
        let dir = scratch("mode");
        let open = key_file(&dir, &[7; 32], 0o644);
        assert_eq!(
            refusal(read(&open).unwrap_err()),
            "mode 0644: others than its owner may read or write it; chmod 600 it"
        );
        let big = key_file(&dir, &[7; 5000], 0o600);
        assert_eq!(
            refusal(read(&big).unwrap_err()),
            "5000 bytes, a key file has at most 4096"
        );
        let short = key_file(&dir, &[7; 8], 0o400);
        assert!(matches!(read(&short), Err(KeyError::Short { len: 8, .. })));
        let good = key_file(&dir, &[7; 32], 0o600);
        assert_eq!(read(&good).unwrap(), vec![7; 32]);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn a_key_file_rewritten_is_a_new_key_once_and_the_same_bytes_are_none() {
        let dir = scratch("again");
        let path = key_file(&dir, &[1; 32], 0o600);
        let (slot, mac) = KeySlot::open(&path).unwrap();
        assert!(slot.read_again().unwrap().is_none());
        assert!(slot.take().is_none());
        key_file(&dir, &[2; 32], 0o600);
        let fresh = slot.read_again().unwrap().expect("new bytes");
        slot.install(fresh);
        let new = slot.take().expect("the new key");
        assert!(slot.take().is_none(), "taken once");
        assert!(slot.read_again().unwrap().is_none(), "now the key in use");
        // The new key signs as a key of those bytes does, the old one not.
        let body = b"a datagram";
        let want = crate::link::mac::Mac::from_key(&[2; 32]).tag(body);
        assert_eq!(new.tag(body), want);
        assert_ne!(mac.tag(body), want);
        let _ = std::fs::remove_dir_all(dir);
    }
}
