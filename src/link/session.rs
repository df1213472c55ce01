//! Which peer the link listens to, and which of its datagrams are new.
//!
//! A link is locked onto one session of one peer (its address and port and
//! the session id it drew at start). While that session lives, datagrams of
//! any other are refused ([`Admit::Foreign`]): a second process on the same
//! host cannot take the robot over by numbering higher. Within the session
//! both the sequence number and the stamp must grow, so a replayed or
//! reordered datagram is refused ([`Admit::Stale`]) however long the link has
//! been quiet. Only after `gap_ns` of silence may another session take the
//! link, and never one seen before ([`Admit::Retired`]): an old datagram
//! replayed later finds its session given up. Silence is counted from the
//! arrival of the locked session's newest datagram numbered above the ones
//! before, taken or not: a robot whose states are refused for their stamps
//! is still there, a replay of its old ones is no sign of life.
//!
//! Stamps on a clock ([`SessionLock::clocked`]) are held to it: the lock
//! keeps, per session, how far the peer's clock runs from this end's (the
//! largest stamp less arrival of its states), and refuses a stamp more
//! than `ahead_ns` beyond that ([`Admit::Ahead`]), so that one state
//! stamped years ahead cannot make every real one after it look stale. A
//! session whose numbering goes on while its every stamp is refused for
//! `gap_ns` (its clock stepped, or one bad stamp of it was taken) is taken
//! again from its next datagram ([`Admit::Reanchored`]): one stamp never
//! locks a session out.
//!
//! A lock may also bound how fast a session's numbers grow
//! ([`SessionLock::with_seq_bound`]): a datagram numbered more than
//! [`SEQ_FLOOR`] plus [`SEQ_PER_TICK`] per tick since the arrival of the
//! newest taken above it is refused ([`Admit::Leap`]) and is no sign of
//! life. Numbers have no re-anchor (a peer whose numbers fall is lost, not
//! half heard), so without the bound one datagram numbered 2^62 would be
//! taken and every real one after it refused as stale.
//!
//! A reader that was itself stopped says so ([`SessionLock::resumed`]):
//! the locked session's silence is then timed from that moment at the
//! earliest, so that a stall of this end never counts as its peer's
//! silence, whatever did or did not reach the socket meanwhile.
//!
//! A session may be given up without another taking the link
//! ([`SessionLock::give_up`]): the daemon does so with a signed session
//! that never echoed its run (a replay of a run's first states).
//!
//! The daemon locks onto robots this way; `rhcd plant` onto daemons (a
//! restarted daemon draws a new session and numbers from 1 again).

use std::net::SocketAddr;

/// Sessions remembered as given up.
const RETIRED: usize = 16;

/// How far a session's seq may leap above its newest taken with no time
/// between them: room for a burst of datagrams queued and read together.
pub const SEQ_FLOOR: u64 = 64;

/// How much more a session's seq may grow per tick since the arrival of its
/// newest taken: eight times a peer numbering once a tick.
pub const SEQ_PER_TICK: u64 = 8;

/// A peer's session: where it speaks from and the id it drew.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Peer {
    /// Its address and port.
    pub addr: SocketAddr,
    /// Its session id.
    pub session: u64,
}

#[cfg(test)]
impl Peer {
    /// Session `session` on 127.0.0.1:`port`: the peers of the link's unit tests.
    pub(crate) fn local(port: u16, session: u64) -> Self {
        Self {
            addr: ([127, 0, 0, 1], port).into(),
            session,
        }
    }
}

/// What [`SessionLock::admit`] made of a datagram.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Admit {
    /// The first datagram of a new session, now the link's (`replaced`: the
    /// session it took over from, after its silence).
    Opened {
        /// The session before, if any.
        replaced: Option<Peer>,
    },
    /// Newer than every datagram of the locked session.
    Fresh,
    /// Of the locked session, taken after `gap_ns` in which all of its
    /// datagrams were refused: its numbering or clock starts again from
    /// this one.
    Reanchored,
    /// Of the locked session, but not newer (a duplicate, reordered, replayed).
    Stale,
    /// Of the locked session, stamped further ahead of its clock than the
    /// lock allows.
    Ahead,
    /// Of the locked session, numbered further above its newest than the
    /// time since that one's arrival allows.
    Leap,
    /// Of another session while the locked one lives.
    Foreign,
    /// Of a session given up before.
    Retired,
}

#[derive(Clone, Copy, Debug)]
struct Locked {
    peer: Peer,
    seq: u64,
    stamp: u64,
    /// The arrival of the session's newest datagram numbered above the
    /// ones before, taken or not.
    heard_ns: u64,
    /// The arrival of the newest taken.
    taken_ns: u64,
    /// The first refused since the newest taken, if any.
    refused_since: Option<u64>,
    /// The largest stamp less arrival of its datagrams taken, ns.
    skew: i128,
}

/// The lock; see the module's page.
#[derive(Clone, Debug)]
pub struct SessionLock {
    locked: Option<Locked>,
    retired: [u64; RETIRED],
    next: usize,
    gap_ns: u64,
    ahead_ns: Option<u64>,
    /// The tick of [`SessionLock::with_seq_bound`], ns.
    seq_tick_ns: Option<u64>,
    /// When this end last resumed reading after a gap of its own.
    resumed_ns: u64,
}

impl SessionLock {
    /// A lock that another session may take after `gap_ns` of silence;
    /// its stamps are counters (any growth is taken).
    pub fn new(gap_ns: u64) -> Self {
        Self {
            locked: None,
            retired: [0; RETIRED],
            next: 0,
            gap_ns,
            ahead_ns: None,
            seq_tick_ns: None,
            resumed_ns: 0,
        }
    }

    /// [`SessionLock::new`] for stamps on the peer's clock, in ns: a stamp
    /// more than `ahead_ns` ahead of the session's clock is refused.
    pub fn clocked(gap_ns: u64, ahead_ns: u64) -> Self {
        Self {
            ahead_ns: Some(ahead_ns),
            ..Self::new(gap_ns)
        }
    }

    /// This lock, refusing a seq more than [`SEQ_FLOOR`] plus
    /// [`SEQ_PER_TICK`] per `tick_ns` since the newest taken arrived above
    /// that one's.
    pub fn with_seq_bound(self, tick_ns: u64) -> Self {
        Self {
            seq_tick_ns: Some(tick_ns.max(1)),
            ..self
        }
    }

    /// The locked session, if any.
    pub fn peer(&self) -> Option<Peer> {
        self.locked.map(|l| l.peer)
    }

    /// Whether the locked session has been silent for more than the gap at
    /// `now_ns` (since its newest datagram numbered above the ones before,
    /// taken or not).
    pub fn silent(&self, now_ns: u64) -> bool {
        self.locked
            .is_some_and(|l| now_ns.saturating_sub(l.heard_ns.max(self.resumed_ns)) > self.gap_ns)
    }

    /// This end reads again at `now_ns` after a gap in its reading (it was
    /// stopped, or not scheduled): the locked session is silent only from
    /// then on, not for the time this end did not read.
    pub fn resumed(&mut self, now_ns: u64) {
        self.resumed_ns = self.resumed_ns.max(now_ns);
    }

    /// Gives the locked session up, for good: the link is free, and the
    /// session is never taken back.
    pub fn give_up(&mut self) -> Option<Peer> {
        let l = self.locked.take()?;
        self.retire(l.peer.session);
        Some(l.peer)
    }

    fn retire(&mut self, session: u64) {
        self.retired[self.next] = session;
        self.next = (self.next + 1) % RETIRED;
    }

    /// Decides on a datagram of `peer` numbered `seq`, stamped `stamp` (both
    /// must grow within a session), that arrived at `now_ns`; records it
    /// when taken.
    pub fn admit(&mut self, peer: Peer, seq: u64, stamp: u64, now_ns: u64) -> Admit {
        if self.retired.contains(&peer.session) {
            return Admit::Retired;
        }
        let skew = i128::from(stamp) - i128::from(now_ns);
        let replaced = match &mut self.locked {
            Some(l) if l.peer == peer => {
                if seq <= l.seq {
                    // A duplicate or a replay: not a sign of life either.
                    return Admit::Stale;
                }
                if let Some(tick) = self.seq_tick_ns {
                    let ticks = now_ns.saturating_sub(l.taken_ns) / tick;
                    let most = SEQ_FLOOR.saturating_add(SEQ_PER_TICK.saturating_mul(ticks));
                    if seq - l.seq > most {
                        // A forgery, not a sign of life: no robot numbers so fast.
                        return Admit::Leap;
                    }
                }
                l.heard_ns = l.heard_ns.max(now_ns);
                let ahead = self.ahead_ns.is_some_and(|a| skew > l.skew + i128::from(a));
                if ahead || stamp <= l.stamp {
                    let since = *l.refused_since.get_or_insert(now_ns);
                    if now_ns.saturating_sub(since) <= self.gap_ns {
                        return if ahead { Admit::Ahead } else { Admit::Stale };
                    }
                    (l.seq, l.stamp, l.skew, l.refused_since) = (seq, stamp, skew, None);
                    l.taken_ns = now_ns;
                    return Admit::Reanchored;
                }
                (l.seq, l.stamp, l.refused_since) = (seq, stamp, None);
                l.taken_ns = now_ns;
                l.skew = l.skew.max(skew);
                return Admit::Fresh;
            }
            Some(l) => {
                // Timed from this end's resumption at the earliest.
                let since = l.heard_ns.max(self.resumed_ns);
                let silent = now_ns.saturating_sub(since) > self.gap_ns;
                // The same id from elsewhere is a copy, never a new session.
                if !silent || l.peer.session == peer.session {
                    return Admit::Foreign;
                }
                let old = l.peer;
                self.retire(old.session);
                Some(old)
            }
            None => None,
        };
        self.locked = Some(Locked {
            peer,
            seq,
            stamp,
            heard_ns: now_ns,
            taken_ns: now_ns,
            refused_since: None,
            skew,
        });
        Admit::Opened { replaced }
    }
}

#[cfg(test)]
mod tests {
    use super::{Admit, Peer, SessionLock};

    fn peer(port: u16, session: u64) -> Peer {
        Peer::local(port, session)
    }

    #[test]
    fn one_session_holds_the_link_until_it_falls_silent() {
        let (a, b) = (peer(1, 11), peer(2, 22));
        let mut s = SessionLock::new(10);
        assert_eq!(s.admit(a, 5, 50, 100), Admit::Opened { replaced: None });
        assert_eq!(s.admit(a, 5, 51, 101), Admit::Stale, "a duplicate seq");
        assert_eq!(s.admit(a, 6, 50, 101), Admit::Stale, "an old stamp");
        assert_eq!(s.admit(b, 99, 99, 102), Admit::Foreign, "an intruder");
        assert_eq!(s.admit(a, 7, 52, 103), Admit::Fresh);
        assert_eq!(s.admit(b, 100, 100, 113), Admit::Foreign, "10 ns is no gap");
        assert_eq!(
            s.admit(a, 3, 40, 200),
            Admit::Stale,
            "a replay after silence"
        );
        assert_eq!(
            s.admit(peer(3, 11), 8, 60, 200),
            Admit::Foreign,
            "its id from another port"
        );
        assert_eq!(s.admit(b, 1, 1, 200), Admit::Opened { replaced: Some(a) });
        assert_eq!(s.admit(b, 2, 2, 201), Admit::Fresh);
        assert_eq!(
            s.admit(a, 9, 90, 400),
            Admit::Retired,
            "a's session is over"
        );
        assert_eq!(s.peer(), Some(b));
    }

    #[test]
    fn a_stamp_far_ahead_is_refused_and_never_locks_the_session_out() {
        let a = peer(1, 11);
        // Stamps on the robot's clock, 5 s ahead of ours; 2 of ahead allowed.
        let mut s = SessionLock::clocked(10, 2);
        assert_eq!(s.admit(a, 1, 5_100, 100), Admit::Opened { replaced: None });
        assert_eq!(s.admit(a, 2, 5_101, 101), Admit::Fresh);
        let year_2038 = 2_145_916_800_000_000_000;
        assert_eq!(s.admit(a, 3, year_2038, 102), Admit::Ahead);
        assert_eq!(
            s.admit(a, 4, 5_105, 103),
            Admit::Fresh,
            "the real one after it"
        );
        // Arriving early (less delay than before) by 2 is still in line,
        // and moves the clock's estimate: ahead counts from there.
        assert_eq!(s.admit(a, 5, 5_108, 104), Admit::Fresh);
        assert_eq!(s.admit(a, 6, 5_110, 105), Admit::Fresh);
        assert_eq!(s.admit(a, 7, 5_114, 106), Admit::Ahead, "3 ahead");
    }

    #[test]
    fn a_clock_stepped_back_is_taken_again_after_the_gap_and_a_replay_is_not() {
        let a = peer(1, 11);
        let mut s = SessionLock::clocked(10, 2);
        assert_eq!(s.admit(a, 1, 1_000, 100), Admit::Opened { replaced: None });
        assert_eq!(s.admit(a, 2, 1_001, 101), Admit::Fresh);
        // Its clock steps back by 500; its seq goes on.
        assert_eq!(s.admit(a, 3, 502, 102), Admit::Stale);
        assert_eq!(s.admit(a, 4, 507, 107), Admit::Stale);
        // Refused and alive: no other session may take the link meanwhile.
        assert_eq!(s.admit(peer(2, 22), 1, 1, 112), Admit::Foreign);
        assert_eq!(
            s.admit(a, 5, 512, 112),
            Admit::Stale,
            "10 is no more than the gap"
        );
        assert_eq!(s.admit(a, 6, 513, 113), Admit::Reanchored);
        assert_eq!(s.admit(a, 7, 514, 114), Admit::Fresh);
        // A replay of its own old states (old seq) is no sign of life...
        assert_eq!(s.admit(a, 2, 1_001, 120), Admit::Stale);
        assert_eq!(s.admit(a, 2, 1_001, 130), Admit::Stale);
        // ... and never re-anchors it; after the robot's silence another
        // session may take the link.
        assert_eq!(
            s.admit(peer(2, 22), 1, 1, 130),
            Admit::Opened { replaced: Some(a) }
        );
    }

    #[test]
    fn a_first_state_stamped_far_ahead_costs_its_session_the_gap_not_for_good() {
        let a = peer(1, 11);
        let mut s = SessionLock::clocked(10, 2);
        assert_eq!(
            s.admit(a, 1, u64::MAX / 2, 100),
            Admit::Opened { replaced: None }
        );
        let taken: Vec<Admit> = (2..30).map(|n| s.admit(a, n, 1_000 + n, 100 + n)).collect();
        let back = taken.iter().position(|a| *a == Admit::Reanchored).unwrap();
        assert!(taken[..back].iter().all(|a| *a == Admit::Stale));
        assert!(taken[back + 1..].iter().all(|a| *a == Admit::Fresh));
        assert_eq!(
            back, 11,
            "refused from its arrival at 102 to 112, taken at 113"
        );
    }
}

#[cfg(test)]
#[path = "session_bounds.rs"]
mod bounds;
