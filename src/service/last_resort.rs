//! The socket file's removal when the process exits at once: a second
//! stopping signal ends the daemon from inside the signal handler, where no
//! destructor runs, so the handler removes the file itself. What it needs is
//! published here when the socket is bound: the path as a C string (made
//! once, never freed, so that a handler reading it cannot meet a freed one)
//! and the file's (device, inode), so that only our own socket is removed.

use std::ffi::CString;
use std::os::unix::ffi::OsStrExt;
use std::path::Path;
use std::sync::atomic::{AtomicPtr, AtomicU64, Ordering};

/// The bound socket's path, or null.
static PATH: AtomicPtr<libc::c_char> = AtomicPtr::new(std::ptr::null_mut());
/// Its file's device and inode.
static DEV: AtomicU64 = AtomicU64::new(0);
static INO: AtomicU64 = AtomicU64::new(0);

/// The socket at `path`, file `id`, is ours from now on.
pub(super) fn publish(path: &Path, id: (u64, u64)) {
    let Ok(c) = CString::new(path.as_os_str().as_bytes()) else {
        return;
    };
    DEV.store(id.0, Ordering::SeqCst);
    INO.store(id.1, Ordering::SeqCst);
    PATH.store(c.into_raw(), Ordering::SeqCst);
}

/// The socket is removed (or about to be): nothing for a handler to do.
pub(super) fn withdraw() {
    PATH.store(std::ptr::null_mut(), Ordering::SeqCst);
}

/// Removes the bound control socket's file if it is still ours. Safe to
/// call from a signal handler: an atomic load, lstat(2) and unlink(2), both
/// async-signal-safe; nothing allocates or locks.
pub fn remove_bound_socket() {
    let path = PATH.load(Ordering::SeqCst);
    if path.is_null() {
        return;
    }
    // SAFETY: `path` came from `CString::into_raw` and is never freed; `st`
    // is a plain struct lstat fills in.
    unsafe {
        let mut st: libc::stat = std::mem::zeroed();
        if libc::lstat(path, &mut st) == 0
            && st.st_dev as u64 == DEV.load(Ordering::SeqCst)
            && st.st_ino as u64 == INO.load(Ordering::SeqCst)
        {
            libc::unlink(path);
        }
    }
}
