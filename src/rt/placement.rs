//! Per-thread OS set-up: affinity, priority, timer slack.

use super::os;
use crossbeam_channel::Sender;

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
            && let Err(e) = os::pin_to_core(core)
        {
            let _ = notices.try_send(format!("{name} thread: {e}; running unpinned"));
        }
        if self.priority > 0
            && let Err(e) = os::set_fifo(self.priority)
        {
            let _ = notices.try_send(format!(
                "{name} thread: SCHED_FIFO priority {} refused ({e}); using the normal scheduler",
                self.priority
            ));
        }
        if self.timer_slack_ns > 0
            && let Err(e) = os::set_timer_slack(self.timer_slack_ns)
        {
            let _ = notices.try_send(format!("{name} thread: timer slack not set ({e})"));
        }
    }
}
