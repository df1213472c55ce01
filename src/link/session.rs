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
//! replayed later finds its session given up.
//!
//! The daemon locks onto robots this way; `rhcd plant` onto daemons (a
//! restarted daemon draws a new session and numbers from 1 again).

use std::net::SocketAddr;

/// Sessions remembered as given up.
const RETIRED: usize = 16;

/// A peer's session: where it speaks from and the id it drew.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Peer {
    /// Its address and port.
    pub addr: SocketAddr,
    /// Its session id.
    pub session: u64,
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
    /// Of the locked session, but not newer (a duplicate, reordered, replayed).
    Stale,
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
    last_ns: u64,
}

/// The lock; see the module's page.
#[derive(Clone, Debug)]
pub struct SessionLock {
    locked: Option<Locked>,
    retired: [u64; RETIRED],
    next: usize,
    gap_ns: u64,
}

impl SessionLock {
    /// A lock that another session may take after `gap_ns` of silence.
    pub fn new(gap_ns: u64) -> Self {
        Self {
            locked: None,
            retired: [0; RETIRED],
            next: 0,
            gap_ns,
        }
    }

    /// The locked session, if any.
    pub fn peer(&self) -> Option<Peer> {
        self.locked.map(|l| l.peer)
    }

    /// Decides on a datagram of `peer` numbered `seq`, stamped `stamp` (both
    /// must grow within a session), received at `now_ns`; records it when
    /// taken.
    pub fn admit(&mut self, peer: Peer, seq: u64, stamp: u64, now_ns: u64) -> Admit {
        if self.retired.contains(&peer.session) {
            return Admit::Retired;
        }
        let replaced = match &mut self.locked {
            Some(l) if l.peer == peer => {
                if seq <= l.seq || stamp <= l.stamp {
                    return Admit::Stale;
                }
                (l.seq, l.stamp, l.last_ns) = (seq, stamp, now_ns);
                return Admit::Fresh;
            }
            Some(l) => {
                let silent = now_ns.saturating_sub(l.last_ns) > self.gap_ns;
                // The same id from elsewhere is a copy, never a new session.
                if !silent || l.peer.session == peer.session {
                    return Admit::Foreign;
                }
                self.retired[self.next] = l.peer.session;
                self.next = (self.next + 1) % RETIRED;
                Some(l.peer)
            }
            None => None,
        };
        self.locked = Some(Locked {
            peer,
            seq,
            stamp,
            last_ns: now_ns,
        });
        Admit::Opened { replaced }
    }
}

#[cfg(test)]
mod tests {
    use super::{Admit, Peer, SessionLock};

    fn peer(port: u16, session: u64) -> Peer {
        Peer {
            addr: ([127, 0, 0, 1], port).into(),
            session,
        }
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
}
