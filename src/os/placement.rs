//! Per-thread OS set-up: affinity, priority, timer slack. Each is a
//! real-time feature of the OS that may be refused (no such core, no
//! privilege); none is required to run, so a refusal is reported once as a
//! notice and the thread runs as it is.

use crossbeam_channel::Sender;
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
    /// Applies the placement to the calling thread; what the OS refused is
    /// sent to `notices` as one message each (logged by the reporter).
    pub fn apply(&self, notices: &Sender<String>) {
        let name = self.name;
        if let Some(core) = self.core
            && let Err(e) = pin_to_core(core)
        {
            let _ = notices.try_send(format!("{name} thread: {e}; running unpinned"));
        }
        if self.priority > 0
            && let Err(e) = set_fifo(self.priority)
        {
            let _ = notices.try_send(format!(
                "{name} thread: SCHED_FIFO priority {} refused ({e}); using the normal scheduler",
                self.priority
            ));
        }
        if self.timer_slack_ns > 0
            && let Err(e) = set_timer_slack(self.timer_slack_ns)
        {
            let _ = notices.try_send(format!("{name} thread: timer slack not set ({e})"));
        }
    }
}

/// Pins the calling thread to `core`.
fn pin_to_core(core: usize) -> Result<(), String> {
    let ids = core_affinity::get_core_ids().ok_or("cannot list cores")?;
    let id = ids
        .into_iter()
        .find(|c| c.id == core)
        .ok_or_else(|| format!("no core {core}"))?;
    if core_affinity::set_for_current(id) {
        Ok(())
    } else {
        Err(format!("cannot pin to core {core}"))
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
