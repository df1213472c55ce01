//! The process's memory: locked against paging for a real-time run, and its
//! resident size as the daemon's summaries report it. Locking returns an
//! error the caller reports once as a warning; it is not required to run.

use std::io;

/// Locks current and future memory of the process against paging.
pub fn lock_memory() -> io::Result<()> {
    // SAFETY: plain flags.
    if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

/// Peak resident memory of this process so far (VmHWM), KiB: what a start-up
/// that allocated and freed large buffers really took.
pub fn rss_peak_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Resident set size of this process in KiB (from /proc/self/statm).
pub fn rss_kib() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    Some(pages * page.max(0) as u64 / 1024)
}
