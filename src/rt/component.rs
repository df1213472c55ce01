//! The daemon as a list of parts. Each thread is a [`Component`]: its name,
//! where it runs, when it ends, and its body, which owns the ring ends,
//! triple buffers and atomics it reads and writes (the fields of its thread's
//! struct). One loop starts them in the list's order, one joins them; the
//! wiring (`rt::run_parts`) makes the list, the supervisor watches it.

use super::error::RtError;
use super::handoff::Shared;
use super::stats::Summary;
use super::threads::{JOIN_GRACE_NS, join_within, spawn};
use crate::control::FastLoop;
use crate::os::{Placement, Refusal, refusal_line};
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long the start waits for every thread to be placed.
const PLACED_WITHIN: Duration = Duration::from_secs(1);

/// What a component's thread hands back when it ends. Returned by value
/// through the thread's join: boxing the large variant would allocate on the
/// fast thread.
#[allow(clippy::large_enum_variant)]
pub enum Ended<const NX: usize, const NU: usize> {
    /// Nothing to keep.
    Nothing,
    /// The fast loop, so that its plan buffers are freed on the main
    /// thread, not on the fast thread.
    FastLoop(FastLoop<NX, NU>),
    /// The reporter's final summary.
    Summary(Summary),
}

/// A component's work: runs until the flag it is given is set.
pub type Body<const NX: usize, const NU: usize> =
    Box<dyn FnOnce(&AtomicBool) -> Ended<NX, NU> + Send>;

/// When a component's thread is told to end, and how it is joined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ends {
    /// On the supervisor's halt ([`Shared::halt`]); joined within
    /// [`JOIN_GRACE_NS`] (one still running then is left behind), in
    /// increasing `join`.
    OnHalt {
        /// Its place in the join order.
        join: u8,
    },
    /// Once every other component has been joined ([`Shared::drained`]), and
    /// joined without a limit: the reporter, which drains what the others
    /// left and writes the final summary.
    Last,
}

/// One thread of the daemon.
pub struct Component<const NX: usize, const NU: usize> {
    /// The OS thread's name.
    pub thread: &'static str,
    /// Where it runs ([`crate::config::RealtimeSpec::seat`]), under its name
    /// in messages (what the OS refused it, [`RtError::Panicked`]).
    pub seat: Placement,
    /// The control path needs it: ending before the halt is a dead thread,
    /// a trip (the control socket is not: it only ever ends on a panic,
    /// reported at the end).
    pub vital: bool,
    /// When it ends.
    pub ends: Ends,
    /// Its work.
    pub body: Body<NX, NU>,
}

/// A started component.
struct Running<const NX: usize, const NU: usize> {
    name: &'static str,
    vital: bool,
    ends: Ends,
    handle: JoinHandle<Ended<NX, NU>>,
}

/// The started components, in the order they were started.
pub struct Threads<const NX: usize, const NU: usize>(Vec<Running<NX, NU>>);

impl<const NX: usize, const NU: usize> Threads<NX, NU> {
    /// Starts `components` in their order, each placed first. What the OS
    /// refused them, with `refused` before (mlockall), is told in one
    /// warning once every thread is placed: the reader sees at once what the
    /// run lacks and why. If one cannot start, those already running are
    /// told to end.
    pub fn start(
        components: impl IntoIterator<Item = Component<NX, NU>>,
        shared: &Shared,
        mut refused: Vec<Refusal>,
    ) -> Result<Self, RtError> {
        let (placed_tx, placed) = crossbeam_channel::unbounded::<Vec<Refusal>>();
        let mut running = Vec::new();
        for c in components {
            let placement = c.seat;
            let flag = match c.ends {
                Ends::OnHalt { .. } => shared.halt.clone(),
                Ends::Last => shared.drained.clone(),
            };
            let (placed_tx, body) = (placed_tx.clone(), c.body);
            let spawned = spawn(c.thread, move || {
                let _ = placed_tx.send(placement.apply());
                drop(placed_tx);
                body(&flag)
            });
            match spawned {
                Ok(handle) => running.push(Running {
                    name: c.seat.name,
                    vital: c.vital,
                    ends: c.ends,
                    handle,
                }),
                Err(e) => {
                    shared.halt.store(true, Ordering::Relaxed);
                    shared.drained.store(true, Ordering::Release);
                    return Err(e);
                }
            }
        }
        drop(placed_tx);
        // Placing takes microseconds; the bound only keeps a thread that
        // died before it from holding the start.
        let deadline = Instant::now() + PLACED_WITHIN;
        for _ in &running {
            match placed.recv_deadline(deadline) {
                Ok(r) => refused.extend(r),
                Err(_) => break,
            }
        }
        if let Some(line) = refusal_line(&refused) {
            tracing::warn!("{line}");
        }
        Ok(Self(running))
    }

    /// True while every vital thread runs. They run until halted, so one
    /// that has ended before that died (it panicked).
    pub fn alive(&self) -> bool {
        self.0
            .iter()
            .filter(|r| r.vital)
            .all(|r| !r.handle.is_finished())
    }

    /// Joins every thread, whatever happened to the others, so that the
    /// reporter still writes the final summary and flushes the record; the
    /// halt must have been set. Returns the final summary, or the first
    /// thread (in join order) that panicked.
    pub fn join(self, shared: &Shared) -> Result<Summary, RtError> {
        let (mut halted, last): (Vec<_>, Vec<_>) = self
            .0
            .into_iter()
            .partition(|r| matches!(r.ends, Ends::OnHalt { .. }));
        halted.sort_by_key(|r| match r.ends {
            Ends::OnHalt { join } => join,
            Ends::Last => u8::MAX,
        });
        let mut panicked = None;
        for r in halted {
            match join_within(r.handle, JOIN_GRACE_NS) {
                // The fast loop's plan buffers are freed here.
                Some(Ok(ended)) => drop(ended),
                Some(Err(_)) => panicked = panicked.or(Some(r.name)),
                None => {}
            }
        }
        shared.drained.store(true, Ordering::Release);
        let mut summary = None;
        for r in last {
            match r.handle.join() {
                Ok(Ended::Summary(s)) => summary = Some(s),
                Ok(_) => {}
                Err(_) => return Err(RtError::Panicked(r.name)),
            }
        }
        if let Some(name) = panicked {
            return Err(RtError::Panicked(name));
        }
        Ok(summary.unwrap_or_default())
    }
}
