//! The plant link: how the daemon reaches a robot in another process.
//!
//! [`protocol`] is the wire format (fixed-size little-endian datagrams,
//! `docs/protocol.md`); [`udp`] is the one transport so far. A transport is
//! two things to the daemon: a receive side that turns datagrams into
//! samples, and a send side the fast thread calls once a tick without
//! blocking. Everything transport-independent about which state counts —
//! the newest sequence wins, a link silent long enough starts a new session —
//! is [`Sequencer`], so that a second transport (shared memory, Zenoh) reuses
//! it and the fast loop does not change.

pub mod protocol;
pub mod udp;

/// Decides which states are new: a sequence number at or below the newest
/// accepted one is a duplicate or arrived out of order, unless the link has
/// been silent for `session_gap_ns` — then the robot may have restarted
/// (its numbers start again) and the next valid state opens a new session.
#[derive(Clone, Copy, Debug)]
pub struct Sequencer {
    newest: Option<u64>,
    last_accept_ns: u64,
    session_gap_ns: u64,
}

impl Sequencer {
    /// A sequencer that opens a new session after `session_gap_ns` of silence.
    pub fn new(session_gap_ns: u64) -> Self {
        Self {
            newest: None,
            last_accept_ns: 0,
            session_gap_ns,
        }
    }

    /// True when the state numbered `seq`, received at `now_ns`, is newer
    /// than every state accepted so far in this session (and records it).
    pub fn admit(&mut self, seq: u64, now_ns: u64) -> bool {
        let silent = now_ns.saturating_sub(self.last_accept_ns) > self.session_gap_ns;
        if self.newest.is_some_and(|n| seq <= n) && !silent {
            return false;
        }
        self.newest = Some(seq);
        self.last_accept_ns = now_ns;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::Sequencer;

    #[test]
    fn newest_wins_within_a_session_and_a_silent_link_starts_a_new_one() {
        let mut s = Sequencer::new(10);
        assert!(s.admit(5, 100));
        assert!(!s.admit(5, 101), "a duplicate");
        assert!(!s.admit(4, 102), "out of order");
        assert!(s.admit(7, 103), "a gap in the numbers is fine");
        assert!(
            !s.admit(6, 113),
            "10 ns of silence is not yet a new session"
        );
        assert!(s.admit(1, 114), "a restarted robot, after the gap");
        assert!(!s.admit(1, 115));
    }
}
