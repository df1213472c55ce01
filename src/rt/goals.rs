//! Goals from the ROS 2 goal topic, tried off the link thread. A goal is a
//! `ctl setpoint`, whose trial takes up to two sampling periods and a
//! second; the link thread, which must take a state and send a command
//! every tick, only posts it here and goes on. A thread of its own hands
//! the goals to the controls one at a time, at most one per sampling
//! period; a goal posted while another waits replaces it (the newest wins)
//! and the one replaced is counted (`ros2_goals_superseded`). A stream of
//! goals, forged or not, so costs the control path nothing and the
//! optimizer at most one trial an interval.

use super::controls::Controls;
use super::handoff::LinkCounters;
use crate::os::Placement;
use crate::service::Command;
use crate::service::command::Point;
use crossbeam_channel::{Receiver, Sender, TrySendError};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// The link thread's end: one goal waits at most, the newest.
pub struct GoalPost {
    tx: Sender<Point>,
    /// The same slot, for taking out the goal a newer one replaces.
    slot: Receiver<Point>,
    counters: Arc<LinkCounters>,
}

impl GoalPost {
    /// A post whose goals a thread of its own (`seat`) hands to `controls`,
    /// at most one every `gap`; goals refused there are counted in
    /// `counters.rejected`, goals replaced here in `counters.goals_superseded`.
    pub fn start(
        controls: Arc<Controls>,
        counters: Arc<LinkCounters>,
        gap: Duration,
        seat: Placement,
    ) -> std::io::Result<Self> {
        let (tx, slot) = crossbeam_channel::bounded(1);
        let rx = slot.clone();
        let c = counters.clone();
        // Not joined: it ends once the post is dropped and its goal tried.
        std::thread::Builder::new()
            .name("rhcd-goals".into())
            .spawn(move || {
                for refusal in seat.apply() {
                    tracing::debug!(%refusal, "ros2 goals: placement refused");
                }
                serve(&rx, &controls, &c, gap);
            })?;
        Ok(Self { tx, slot, counters })
    }

    /// Posts `p` without waiting: it replaces a goal not yet tried.
    pub fn post(&self, p: Point) {
        let mut p = p;
        loop {
            match self.tx.try_send(p) {
                Ok(()) => return,
                Err(TrySendError::Disconnected(_)) => {
                    // The goal thread is gone (it panicked): the goal is lost.
                    self.counters.rejected.fetch_add(1, Ordering::Relaxed);
                    return;
                }
                Err(TrySendError::Full(back)) => {
                    p = back;
                    if self.slot.try_recv().is_ok() {
                        self.counters
                            .goals_superseded
                            .fetch_add(1, Ordering::Relaxed);
                    }
                }
            }
        }
    }
}

/// Tries each goal of `rx` in turn, starting them `gap` apart at least,
/// until the post is dropped.
fn serve(rx: &Receiver<Point>, controls: &Controls, counters: &LinkCounters, gap: Duration) {
    while let Ok(point) = rx.recv() {
        let started = Instant::now();
        let reply = controls.handle(&Command::Setpoint { point });
        if !reply.ok {
            counters.rejected.fetch_add(1, Ordering::Relaxed);
        }
        std::thread::sleep(gap.saturating_sub(started.elapsed()));
    }
}
