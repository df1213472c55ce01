//! Waiting for a file descriptor with a high-resolution timeout.

use std::os::fd::AsRawFd;

/// Waits at most `timeout_ns` for `fd` to be readable (ppoll: a timeout in
/// ns, where a socket's own receive timeout counts in scheduler ticks of
/// several ms and epoll's in whole ms). Returns early on a signal too.
pub fn wait_readable(fd: &impl AsRawFd, timeout_ns: u64) {
    let mut pfd = libc::pollfd {
        fd: fd.as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    let ts = libc::timespec {
        tv_sec: (timeout_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (timeout_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: one valid pollfd, a valid timespec, no signal mask.
    unsafe { libc::ppoll(&mut pfd, 1, &ts, std::ptr::null()) };
}
