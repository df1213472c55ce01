//! ROS 2 as a [`Transport`] (`docs/ros2.md`): states from the state topic,
//! locked onto one publisher (its writer GUID is the session) whose
//! `header.stamp` must grow; each tick's command on the command topic, a
//! zero command in the safe state; goals posted to be tried off this thread
//! as `ctl setpoint` ([`GoalPost`]); and a diagnostics status at each summary.

use super::goals::GoalPost;
use super::handoff::{LinkCommand, LinkCounters, Progress};
use super::link_thread::{Accepted, Transport};
use super::ros2_diagnostics::diagnostics;
use super::stats::Summary;
use crate::link::session::{Admit, Peer, SessionLock};
use crate::link::setup::Unwrap;
use crate::os::clock::now_ns;
use crate::ros2::node::{Ros2Node, Taken};
use crate::ros2::notes::Ros2Notes;
use crate::service::command::Point;
use crossbeam_channel::Receiver;
use std::net::{Ipv4Addr, SocketAddr};
use std::sync::Arc;
use std::sync::atomic::Ordering;

/// Arrivals remembered for the round trip: more than the states that can
/// arrive between a state and the command that answers it.
const ARRIVALS: usize = 64;
/// How long the last zero command is given to leave before the node goes.
const FINAL_LINGER_MS: u64 = 50;
/// Refused messages one [`Transport::take`] skips before it gives up.
const REFUSALS_PER_TAKE: usize = 64;

/// A writer GUID as a session of the lock: its 16 bytes folded to 64 bits
/// (FNV-1a), with no address (DDS hides it).
fn peer(guid: &[u8; 16]) -> Peer {
    let session = guid.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    Peer {
        addr: SocketAddr::from((Ipv4Addr::UNSPECIFIED, 0)),
        session,
    }
}

/// Everything the ROS 2 link owns.
pub struct Ros2Transport<const NX: usize> {
    /// The node and its endpoints.
    pub node: Ros2Node<NX>,
    /// Which publisher holds the link.
    pub lock: SessionLock,
    /// The robot's angles, made continuous.
    pub unwrap: Unwrap<NX>,
    /// What has been logged.
    pub notes: Ros2Notes,
    /// Shared with the reporter.
    pub counters: Arc<LinkCounters>,
    /// Where goals go, to be tried as `ctl setpoint` off this thread.
    pub goals: GoalPost,
    /// The reporter's periodic summaries, for diagnostics.
    pub summaries: Receiver<Summary>,
    /// The fast loop's progress: whether it is in its safe state now.
    pub progress: Arc<Progress>,
    /// Accepted states so far.
    pub seq: u64,
    /// (seq, arrival ns) of recent states, by seq mod [`ARRIVALS`].
    pub arrivals: [(u64, u64); ARRIVALS],
    /// The newest seq a command answered (its round trip recorded).
    pub answered: u64,
    /// The summary before, for what changed since.
    pub last: Option<Summary>,
}

impl<const NX: usize> Ros2Transport<NX> {
    /// A transport over `node`, posting goals to `goals`.
    pub fn new(
        node: Ros2Node<NX>,
        lock: SessionLock,
        unwrap: Unwrap<NX>,
        counters: Arc<LinkCounters>,
        goals: GoalPost,
        summaries: Receiver<Summary>,
        progress: Arc<Progress>,
    ) -> Self {
        Self {
            node,
            lock,
            unwrap,
            notes: Ros2Notes::default(),
            counters,
            goals,
            summaries,
            progress,
            seq: 0,
            arrivals: [(0, 0); ARRIVALS],
            answered: 0,
            last: None,
        }
    }

    fn goals(&mut self) {
        let notes = &mut self.notes;
        self.node.take_frames(|why| notes.transform_refused(why));
        while let Some(goal) = self.node.take_goal() {
            match goal {
                // The set point is (x, y); the heading is not used yet.
                Ok(p) => self.goals.post(Point { x: p.x, y: p.y }),
                Err(why) => {
                    self.counters.rejected.fetch_add(1, Ordering::Relaxed);
                    self.notes.goal_refused(why.as_ref());
                }
            }
        }
    }
}

impl<const NX: usize, const NU: usize> Transport<NX, NU> for Ros2Transport<NX> {
    fn wait(&mut self, timeout_ns: u64) {
        self.node.wait(timeout_ns);
    }

    fn take(&mut self) -> Option<Accepted<NX>> {
        let c = &self.counters;
        for _ in 0..REFUSALS_PER_TAKE {
            match self.node.take_state()? {
                Taken::Refused(why) => {
                    c.rejected.fetch_add(1, Ordering::Relaxed);
                    self.notes.refused(why.as_ref());
                }
                Taken::State(x, stamp_ns, guid) => {
                    let now = now_ns();
                    let p = peer(&guid);
                    match self.lock.admit(p, self.seq + 1, stamp_ns, now) {
                        Admit::Fresh => {}
                        Admit::Opened { replaced } => {
                            self.unwrap.reset();
                            self.notes.opened(&guid, replaced.is_some());
                        }
                        Admit::Reanchored => self.notes.reanchored(),
                        refused @ (Admit::Stale | Admit::Ahead | Admit::Leap) => {
                            c.rejected.fetch_add(1, Ordering::Relaxed);
                            self.notes.stale(refused == Admit::Ahead);
                            continue;
                        }
                        Admit::Foreign | Admit::Retired => {
                            c.rejected.fetch_add(1, Ordering::Relaxed);
                            self.notes.foreign(&guid);
                            continue;
                        }
                    }
                    self.seq += 1;
                    c.messages_in.fetch_add(1, Ordering::Relaxed);
                    self.arrivals[self.seq as usize % ARRIVALS] = (self.seq, now);
                    return Some(Accepted {
                        x: self.unwrap.apply(x),
                        seq: self.seq,
                        stamp_ns,
                        at_ns: now,
                    });
                }
            }
        }
        None
    }

    /// Publishes `c`'s input, or a zero command for a STOP.
    fn send(&mut self, c: &LinkCommand<NU>) {
        let zero = [0.0; NU];
        let u = if c.stop { &zero[..] } else { c.u.as_slice() };
        if !self.node.publish(u, c.stamp_ns) {
            self.counters.send_errors.fetch_add(1, Ordering::Relaxed);
        }
        let (seq, at) = self.arrivals[c.answers as usize % ARRIVALS];
        if c.answers > self.answered && seq == c.answers {
            self.answered = c.answers;
            self.counters.rtt.lock().record(now_ns().saturating_sub(at));
        }
    }

    fn between(&mut self) {
        self.goals();
        if let Ok(s) = self.summaries.try_recv() {
            let stopped = self.progress.stopped.load(Ordering::Relaxed);
            let d = diagnostics(&s, self.last.as_ref(), stopped, &self.node.name());
            self.node.publish_diagnostics(d);
            self.last = Some(s);
        }
    }

    /// A zero command, so that a robot that holds its last command (a
    /// `forward_command_controller`) stops when the daemon goes.
    fn finish(&mut self) {
        self.node.publish(&[0.0; NU], 0);
        // RustDDS sends from its own thread: give it the moment to.
        std::thread::sleep(std::time::Duration::from_millis(FINAL_LINGER_MS));
    }
}
