//! Reading a file a user names, whatever is there, within a bounded time and
//! memory: the config file (`--config`, reread on SIGHUP) and the record
//! `rhcd plot` draws. A FIFO without a writer would hold the reader for good
//! and /dev/zero would be read until memory ran out, so the file is opened
//! without blocking, refused unless it is a regular file as opened (even
//! when a symlink is swapped between a check and the open), and at most the
//! cap + 1 bytes are read, so that a file that grows while it is read is
//! refused, not taken whole.

use std::io::{self, Read};
use std::path::Path;

/// Why a file was not read.
#[derive(Debug, thiserror::Error)]
pub enum BoundedReadError {
    /// The OS could not open or read it.
    #[error("{0}")]
    Io(#[from] io::Error),
    /// It is a FIFO, a device or a directory.
    #[error("not a regular file (a FIFO, a device or a directory is not read)")]
    NotRegular,
    /// It is larger than the cap: `size` as its metadata said, `None` when
    /// it grew past the cap while it was read.
    #[error("{}; at most {cap} bytes are read", match size {
        Some(n) => format!("{n} bytes"),
        None => "more bytes than its size said".to_string(),
    })]
    TooLarge {
        /// Its size, if known before reading.
        size: Option<u64>,
        /// The cap, bytes.
        cap: u64,
    },
}

/// The bytes of the regular file at `path`, at most `cap` of them.
pub fn read_regular(path: &Path, cap: u64) -> Result<Vec<u8>, BoundedReadError> {
    use std::os::unix::fs::OpenOptionsExt;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
        .open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(BoundedReadError::NotRegular);
    }
    if meta.len() > cap {
        return Err(BoundedReadError::TooLarge {
            size: Some(meta.len()),
            cap,
        });
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(cap + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(BoundedReadError::TooLarge { size: None, cap });
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_device_a_fifo_and_a_directory_are_refused_and_a_file_past_the_cap_too() {
        let e = read_regular(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(matches!(e, BoundedReadError::NotRegular), "{e}");
        let e = read_regular(Path::new("/"), 1 << 20).unwrap_err();
        assert!(matches!(e, BoundedReadError::NotRegular), "{e}");
        let dir = std::env::temp_dir();
        let fifo = dir.join(format!("rhcd-bounded-fifo-{}", std::process::id()));
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: mkfifo(3) on a NUL-terminated path we own.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let e = read_regular(&fifo, 1 << 20);
        let _ = std::fs::remove_file(&fifo);
        assert!(matches!(e, Err(BoundedReadError::NotRegular)), "{e:?}");
        let file = dir.join(format!("rhcd-bounded-file-{}", std::process::id()));
        std::fs::write(&file, b"0123456789").unwrap();
        let whole = read_regular(&file, 10).unwrap();
        let e = read_regular(&file, 9).unwrap_err();
        let _ = std::fs::remove_file(&file);
        assert_eq!(whole, b"0123456789");
        assert_eq!(e.to_string(), "10 bytes; at most 9 bytes are read");
    }
}
