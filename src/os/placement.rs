//! Per-thread OS set-up: affinity, priority, timer slack. Each is a
//! real-time feature of the OS that may be refused (no such core, no
//! privilege); none is required to run, so a refusal is told once, with the
//! others, and the thread runs as it is.

use super::refusal::Refusal;
use std::io;

/// How one thread is placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// The thread's name, for messages.
    pub name: &'static str,
    /// Core to pin to, if any.
    pub core: Option<usize>,
    /// SCHED_FIFO priority (0: leave the normal scheduler).
    pub priority: i32,
    /// Timer slack, ns (0: leave as is).
    pub timer_slack_ns: u64,
}

impl Placement {
    /// Applies the placement to the calling thread; returns what the OS
    /// refused, for [`super::refusal_line`] to tell with the rest.
    pub fn apply(&self) -> Vec<Refusal> {
        let thread = self.name;
        let mut refused = Vec::new();
        if let Some(core) = self.core
            && let Err(why) = pin_to_core(core)
        {
            refused.push(Refusal::Pin { thread, why });
        }
        if self.priority > 0
            && let Err(error) = set_fifo(self.priority)
        {
            refused.push(Refusal::Fifo {
                thread,
                priority: self.priority,
                error,
            });
        }
        if self.timer_slack_ns > 0
            && let Err(error) = set_timer_slack(self.timer_slack_ns)
        {
            refused.push(Refusal::TimerSlack { thread, error });
        }
        refused
    }
}

/// Moves every thread of this process off `core`, onto the other cores it
/// may use. Threads created later inherit their
/// creator's cores, and the seated ones pin themselves, so after this call
/// only the threads placed there run on `core`: for the fast core, the
/// supervisor's 2 ms poll and the log writer no longer wake on it (traced
/// before: a third of the supervisor's timers, some 170 a second, fired on
/// the fast core, each a timer interrupt beside the fast loop's).
pub fn keep_threads_off(core: usize) -> Result<(), String> {
    // SAFETY: cpu_set_t is plain data; all-zero is the empty set.
    let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
    let size = std::mem::size_of::<libc::cpu_set_t>();
    // SAFETY: pid 0 is the calling thread; `set` is valid for `size` bytes.
    if unsafe { libc::sched_getaffinity(0, size, &mut set) } != 0 {
        return Err(format!(
            "cannot read the cores ({})",
            io::Error::last_os_error()
        ));
    }
    if core >= libc::CPU_SETSIZE as usize {
        return Err(format!("no core {core}"));
    }
    // SAFETY: `core` is below CPU_SETSIZE.
    unsafe { libc::CPU_CLR(core, &mut set) };
    // SAFETY: `set` is initialized.
    if unsafe { libc::CPU_COUNT(&set) } == 0 {
        return Err(format!("no core but {core} to run them on"));
    }
    let tasks =
        std::fs::read_dir("/proc/self/task").map_err(|e| format!("cannot list threads ({e})"))?;
    for tid in tasks
        .flatten()
        .filter_map(|t| t.file_name().to_str()?.parse::<libc::pid_t>().ok())
    {
        // SAFETY: `tid` names a thread of this process (one that ended
        // since is refused with ESRCH, which leaves nothing to move);
        // `set` is valid for `size` bytes.
        unsafe { libc::sched_setaffinity(tid, size, &set) };
    }
    Ok(())
}

/// Pins the calling thread to `core`, whatever cores it inherited (the
/// supervisor's, without the fast core, after [`keep_threads_off`]).
fn pin_to_core(core: usize) -> Result<(), String> {
    if core >= libc::CPU_SETSIZE as usize {
        return Err(format!("no core {core}"));
    }
    if core_affinity::set_for_current(core_affinity::CoreId { id: core }) {
        Ok(())
    } else {
        Err(format!(
            "cannot pin to core {core} ({})",
            io::Error::last_os_error()
        ))
    }
}

/// Switches the calling thread to SCHED_FIFO at `priority` (1..=99).
fn set_fifo(priority: i32) -> io::Result<()> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: pid 0 is the calling thread; `param` is a valid pointer.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

/// Sets the calling thread's timer slack (how late the kernel may wake it).
fn set_timer_slack(ns: u64) -> io::Result<()> {
    // SAFETY: PR_SET_TIMERSLACK takes one unsigned long argument.
    if unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, ns as libc::c_ulong, 0, 0, 0) } == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}
