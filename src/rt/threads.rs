//! Starting the daemon's threads, and joining them without waiting forever.

use super::error::RtError;
use crate::os::clock;
use std::thread;

/// Stack of each thread.
const STACK: usize = 512 * 1024;

/// How long a halted thread may take to end before it is left behind, ns.
pub const JOIN_GRACE_NS: u64 = 500_000_000;

/// Joins `handle` if its thread ends within `grace_ns`; one still running
/// then (stalled) is left behind, and ends with the process, so that a stuck
/// thread never holds up the final summary or the exit.
pub fn join_within<T>(handle: thread::JoinHandle<T>, grace_ns: u64) -> Option<thread::Result<T>> {
    let end = clock::now_ns() + grace_ns;
    while !handle.is_finished() && clock::now_ns() < end {
        clock::sleep_ns(1_000_000);
    }
    handle.is_finished().then(|| handle.join())
}

pub fn spawn<T: Send + 'static>(
    name: &'static str,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<thread::JoinHandle<T>, RtError> {
    thread::Builder::new()
        .name(name.into())
        .stack_size(STACK)
        .spawn(f)
        .map_err(RtError::Spawn)
}
