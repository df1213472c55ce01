//! The UDP link as a [`Transport`]: it takes state datagrams, keeps the
//! valid, allowed, newest ones of the robot session it is locked onto and
//! unwraps their angles; it signs and sends each tick's input to that
//! session.

use super::handoff::{LinkCommand, LinkCounters};
use super::link_thread::{Accepted, Transport};
use crate::link::key::KeySlot;
use crate::link::notes::Notes;
use crate::link::protocol::{InputDatagram, MAX_DATAGRAM, Wire};
use crate::link::run::RunBinding;
use crate::link::session::{Admit, Peer, SessionLock};
use crate::link::setup::Unwrap;
use crate::link::udp::{Received, UdpLink};
use std::sync::Arc;
use std::sync::atomic::Ordering;

/// Refused datagrams one [`Transport::take`] skips before it gives up
/// (the socket's own skipping of disallowed sources counts too): few, so
/// that the link thread's read budget is looked at often under a flood
/// (2 to 11 µs a datagram here; at 32 a take, the budget of half a tick
/// was overrun to 61 % of the core).
const REFUSALS_PER_TAKE: usize = 8;

/// Everything the UDP link owns.
pub struct UdpTransport<const NX: usize> {
    /// The daemon's socket.
    pub link: UdpLink,
    /// The model's identity and the key, for every datagram.
    pub wire: Wire,
    /// The key file, read again on reload: a new key is taken between sends.
    pub key: Option<Arc<KeySlot>>,
    /// The daemon's run nonce (its session id, in every input), and which
    /// states echo it.
    pub run: RunBinding,
    /// Which robot session holds the link, and which of its states are new;
    /// inputs go to it.
    pub lock: SessionLock,
    /// The robot's angles, made continuous.
    pub unwrap: Unwrap<NX>,
    /// What has been logged.
    pub notes: Notes,
    /// The robot-side timeout sent with every input, ns.
    pub timeout_ns: u64,
    /// Shared with the reporter.
    pub counters: Arc<LinkCounters>,
    /// A gap between two reads longer than this is a stall of this thread
    /// (the sample age, ns): the robot's silence counts from the next read.
    pub stalled_ns: u64,
    /// When the socket was last read, ns.
    pub read_ns: u64,
}

impl<const NX: usize, const NU: usize> Transport<NX, NU> for UdpTransport<NX> {
    fn wait(&mut self, timeout_ns: u64) {
        self.link.wait(timeout_ns);
    }

    fn take(&mut self) -> Option<Accepted<NX>> {
        let mut buf = [0u8; MAX_DATAGRAM + 1];
        // The thread reads at least once a tick; a longer gap is a stall of
        // its own (SIGSTOP, a host that did not schedule it), during which
        // the robot's states may not have been received: the stall is not
        // its robot's silence.
        let read = crate::os::clock::now_ns();
        if self.read_ns != 0 && read.saturating_sub(self.read_ns) > self.stalled_ns {
            self.lock.resumed(read);
        }
        self.read_ns = read;
        let c = &self.counters;
        // Refusals are skipped, a bounded number of datagrams at a time: a
        // flood must not keep this thread from its send.
        let mut budget = REFUSALS_PER_TAKE;
        while budget > 0 {
            match self.link.receive::<NX>(&self.wire, &mut buf) {
                Received::Nothing => return None,
                Received::Refused(why, from) => {
                    c.rejected.fetch_add(1, Ordering::Relaxed);
                    self.notes.refused(&why, from);
                    budget -= 1;
                }
                Received::Disallowed(from, n) => {
                    c.rejected.fetch_add(n, Ordering::Relaxed);
                    self.notes.disallowed(from);
                    budget = budget.saturating_sub(n as usize);
                }
                Received::State(d, addr, now) => {
                    let peer = Peer {
                        addr,
                        session: d.session,
                    };
                    // Before the lock: a state of another run is no sign
                    // of its session's life.
                    if let Err(why) = self.run.check(peer, d.daemon_session, now) {
                        c.rejected.fetch_add(1, Ordering::Relaxed);
                        self.notes.unbound(peer, why, self.run.run());
                        budget -= 1;
                        continue;
                    }
                    match self.lock.admit(peer, d.seq, d.stamp_ns, now) {
                        Admit::Fresh => {}
                        Admit::Opened { replaced } => {
                            self.unwrap.reset();
                            self.notes.opened(peer, replaced);
                        }
                        Admit::Reanchored => self.notes.reanchored(peer),
                        refused @ (Admit::Stale | Admit::Ahead | Admit::Leap) => {
                            c.out_of_order.fetch_add(1, Ordering::Relaxed);
                            match refused {
                                Admit::Ahead => self.notes.ahead(peer),
                                Admit::Leap => self.notes.leap(peer),
                                _ => self.notes.stale(peer),
                            }
                            budget -= 1;
                            continue;
                        }
                        Admit::Foreign | Admit::Retired => {
                            c.rejected.fetch_add(1, Ordering::Relaxed);
                            self.notes.foreign(peer, self.lock.peer());
                            budget -= 1;
                            continue;
                        }
                    }
                    if d.rtt_ns > 0 {
                        c.rtt.lock().record(d.rtt_ns);
                    }
                    return Some(Accepted {
                        x: self.unwrap.apply(d.x),
                        seq: d.seq,
                        stamp_ns: d.stamp_ns,
                        at_ns: now,
                    });
                }
            }
        }
        None
    }

    fn between(&mut self) {
        if let Some(mac) = self.key.as_ref().and_then(|k| k.take()) {
            self.wire.replace_key(mac);
            tracing::info!("link.key_file read again: its new key signs and checks from now on");
        }
    }

    /// Sends `c` to the locked session; a STOP carries zeros.
    fn send(&mut self, c: &LinkCommand<NU>) {
        let Some(peer) = self.lock.peer() else { return };
        let now = crate::os::clock::now_ns();
        // A signed session that has echoed nothing of this run and fell
        // silent is a replay of a run's first states: its inputs would go
        // to the replayer for as long as the run lasts, and its silence
        // alone does not free the link while no other robot comes.
        if self.run.unanswered(now) && self.lock.silent(now) {
            self.lock.give_up();
            self.notes.given_up(peer);
            return;
        }
        self.run.sending(peer, now);
        let mut buf = [0u8; MAX_DATAGRAM];
        let input = InputDatagram {
            daemon_session: self.run.run(),
            robot_session: peer.session,
            seq: c.tick,
            answers: c.answers,
            stamp_ns: c.stamp_ns,
            timeout_ns: self.timeout_ns,
            stop: c.stop,
            u: c.u,
        };
        if self
            .link
            .send(self.wire.encode_input(&input, &mut buf), peer.addr)
            .is_err()
        {
            self.counters.send_errors.fetch_add(1, Ordering::Relaxed);
        }
    }
}
