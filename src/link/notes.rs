//! What the daemon's link thread says in its log about its robots: each
//! session it adopts, and the first of each kind of refusal (per reason for
//! refused datagrams, per locked session for intruders and stale states),
//! so that a refusal is seen once without a flood at the tick rate. The
//! counters count every one.

use super::protocol::Refused;
use super::run::Unbound;
use super::session::Peer;
use std::net::SocketAddr;

/// Bits [`bit`] uses: a caller's own reasons start here.
pub const REFUSED_BITS: u32 = 12;

/// Which refusals have been logged.
#[derive(Clone, Copy, Debug, Default)]
pub struct Notes {
    refused: u32,
    disallowed: bool,
    foreign: bool,
    stale: bool,
    ahead: bool,
    leap: bool,
    other_run: bool,
    unechoed: bool,
}

/// One bit per reason the protocol refuses a datagram for (bits 0 to 11),
/// for whoever logs the first of each: the daemon here, `rhcd plant` for
/// its inputs (which numbers its own reasons from [`REFUSED_BITS`] on).
pub fn bit(why: &Refused) -> u32 {
    1 << match why {
        Refused::Size { .. } => 0,
        Refused::Magic => 1,
        Refused::Version(_) => 2,
        Refused::Flags(_) => 3,
        Refused::Model { .. } => 4,
        Refused::Dimensions { .. } => 5,
        Refused::Unsigned => 6,
        Refused::Signed => 7,
        Refused::Mac => 8,
        Refused::Session => 9,
        Refused::NonFinite => 10,
        Refused::Reserved(_) => 11,
    }
}

impl Notes {
    /// A robot session taken (after `replaced` fell silent, if any).
    pub fn opened(&mut self, peer: Peer, replaced: Option<Peer>) {
        self.foreign = false;
        self.stale = false;
        self.ahead = false;
        self.leap = false;
        self.unechoed = false;
        match replaced {
            None => tracing::info!(
                "robot session {:#018x} from {} adopted",
                peer.session,
                peer.addr
            ),
            Some(old) => tracing::warn!(
                "robot session {:#018x} from {} adopted: session {:#018x} from {} was silent for twice safety.max_sample_age",
                peer.session,
                peer.addr,
                old.session,
                old.addr
            ),
        }
    }

    /// A datagram refused by the protocol's checks.
    pub fn refused(&mut self, why: &Refused, from: SocketAddr) {
        if self.refused & bit(why) == 0 {
            self.refused |= bit(why);
            tracing::warn!(
                "a datagram from {from} refused: {why} (counted in rejected_datagrams; logged once)"
            );
        }
    }

    /// A datagram from an address not in `link.allow`.
    pub fn disallowed(&mut self, from: SocketAddr) {
        if !self.disallowed {
            self.disallowed = true;
            tracing::warn!(
                "a datagram from {from} refused: not in link.allow (counted in rejected_datagrams; logged once)"
            );
        }
    }

    /// A state of another session than `locked`'s.
    pub fn foreign(&mut self, from: Peer, locked: Option<Peer>) {
        if self.foreign {
            return;
        }
        self.foreign = true;
        let Some(l) = locked else { return };
        tracing::warn!(
            "states of session {:#018x} from {} refused: the link holds session {:#018x} from {} until it is silent for twice safety.max_sample_age, and a session given up is never taken back (counted in rejected_datagrams; logged once per session)",
            from.session,
            from.addr,
            l.session,
            l.addr
        );
    }

    /// A state of the locked session not newer than its newest.
    pub fn stale(&mut self, from: Peer) {
        if !self.stale {
            self.stale = true;
            tracing::warn!(
                "a state of session {:#018x} from {} refused: its seq or stamp_ns is not above the newest (a duplicate, reordered or replayed state; counted in out_of_order; logged once per session)",
                from.session,
                from.addr
            );
        }
    }

    /// A state of the locked session stamped too far ahead of its clock.
    pub fn ahead(&mut self, from: Peer) {
        if !self.ahead {
            self.ahead = true;
            tracing::warn!(
                "a state of session {:#018x} from {} refused: its stamp_ns runs more than safety.max_sample_age ahead of the robot's clock as its states have shown it (counted in out_of_order; logged once per session)",
                from.session,
                from.addr
            );
        }
    }

    /// A state of the locked session numbered too far above its newest.
    pub fn leap(&mut self, from: Peer) {
        if !self.leap {
            self.leap = true;
            tracing::warn!(
                "a state of session {:#018x} from {} refused: its seq leaps further above the newest than 64 and 8 per control.tick since that one arrived (a forged state; counted in out_of_order; logged once per session)",
                from.session,
                from.addr
            );
        }
    }

    /// A signed session given up: it echoed nothing of this run in twice
    /// the sample age after its first input, then fell silent.
    pub fn given_up(&mut self, peer: Peer) {
        tracing::warn!(
            "robot session {:#018x} from {} given up: it never echoed this run's daemon_session in twice safety.max_sample_age after its first input, then was silent for as long (a replay of a run's first states); no more inputs go to it",
            peer.session,
            peer.addr
        );
    }

    /// A state refused for the daemon run it names (this one's: `run`).
    pub fn unbound(&mut self, from: Peer, why: Unbound, run: u64) {
        let said = match why {
            Unbound::OtherRun(_) => &mut self.other_run,
            Unbound::Unechoed => &mut self.unechoed,
        };
        if std::mem::replace(said, true) {
            return;
        }
        match why {
            Unbound::OtherRun(other) => tracing::warn!(
                "a state of session {:#018x} from {} refused: it names daemon run {other:#018x}, not this one ({run:#018x}): recorded in another run, or a robot still following a daemon that ended (it draws a new session after 1 s without inputs) (counted in rejected_datagrams; logged once)",
                from.session,
                from.addr
            ),
            Unbound::Unechoed => tracing::warn!(
                "a state of session {:#018x} from {} refused: it names no daemon run (0) after inputs of this one ({run:#018x}) went to its session for twice safety.max_sample_age (a replay from the start of a run, or a robot that does not echo daemon_session) (counted in rejected_datagrams; logged once per session)",
                from.session,
                from.addr
            ),
        }
    }

    /// The locked session taken again after its stamps were refused for
    /// twice the sample age while its seq went on.
    pub fn reanchored(&mut self, peer: Peer) {
        tracing::warn!(
            "robot session {:#018x} from {} taken again from its newest state: its stamps were refused for twice safety.max_sample_age while its seq went on (its clock stepped, or a bad stamp was taken)",
            peer.session,
            peer.addr
        );
    }
}
