//! Per-thread OS set-up (affinity, priority, timer slack) and the shared time base.

use super::os;
use crossbeam_channel::Sender;

/// The daemon's time base: tick n of the plant is at `epoch + n·period`, tick
/// n of the fast loop half a period later, so that each tick reads the sample
/// of the same instant and the plant's next step holds the input just written
/// (the simulator's sample-and-hold, in wall-clock time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// CLOCK_MONOTONIC time of tick 0, ns.
    pub epoch_ns: u64,
    /// The tick period, ns.
    pub period_ns: u64,
    /// The tick period, seconds.
    pub dt: f64,
}

impl Timing {
    /// Deadline of plant tick `n`.
    pub fn plant_deadline(&self, n: u64) -> u64 {
        self.epoch_ns + n * self.period_ns
    }
    /// Deadline of fast-loop tick `n`.
    pub fn fast_deadline(&self, n: u64) -> u64 {
        self.plant_deadline(n) + self.period_ns / 2
    }
}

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
