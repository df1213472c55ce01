//! Which daemon run a state belongs to. The daemon draws a random run
//! nonce at start (its `daemon_session`, in every input); a robot echoes the
//! nonce of the inputs it has taken in every state
//! ([`super::protocol::StateDatagram::daemon_session`]), 0 before the first.
//! The MAC covers the echo, so a signed state recorded in one run cannot be
//! made to name another.
//!
//! A state naming another run is refused always ([`Unbound::OtherRun`]): a
//! state recorded in an earlier run, or a robot still following a daemon
//! that has ended (it draws a new session after a second without inputs,
//! and that one echoes 0). A state echoing 0 may start a session, since no
//! robot knows the nonce before its first input; on a signed link, once
//! inputs have gone to that session for `grace_ns` (the robot's states
//! already on their way echo 0 still), only states echoing this run's nonce
//! count ([`Unbound::Unechoed`]). A replay of states recorded at the very
//! start of a run can therefore at most open a session that falls silent
//! `grace_ns` after its first input; one that has echoed nothing by then
//! is no robot following this run ([`RunBinding::unanswered`]), and the
//! daemon gives it up once it is silent, instead of sending inputs to the
//! replayer's address for as long as the run lasts. Without a key any
//! process may open a session of its own and read the nonce from the inputs
//! it is then sent, so requiring the echo there would bind nothing.

use super::session::Peer;

/// Why a state was refused for the run it names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unbound {
    /// It echoes another daemon run's nonce.
    OtherRun(u64),
    /// It echoes 0 after its session has been sent inputs for the grace.
    Unechoed,
}

/// This run's nonce and the session inputs go to; see the module's page.
#[derive(Clone, Copy, Debug)]
pub struct RunBinding {
    run: u64,
    grace_ns: u64,
    signed: bool,
    /// The session sent inputs, and when its first one was sent.
    sent: Option<(Peer, u64)>,
    /// A state of that session has echoed this run.
    echoed: bool,
}

impl RunBinding {
    /// The run `run` (never 0); a state echoing 0 is taken until `grace_ns`
    /// after its session's first input when `signed`, always otherwise.
    pub fn new(run: u64, grace_ns: u64, signed: bool) -> Self {
        Self {
            run,
            grace_ns,
            signed,
            sent: None,
            echoed: false,
        }
    }

    /// This run's nonce.
    pub fn run(&self) -> u64 {
        self.run
    }

    /// An input to `peer` is sent at `now_ns`.
    pub fn sending(&mut self, peer: Peer, now_ns: u64) {
        if self.sent.is_none_or(|(p, _)| p != peer) {
            self.sent = Some((peer, now_ns));
            self.echoed = false;
        }
    }

    /// Whether, at `now_ns`, the session inputs go to has been sent them
    /// for more than `grace_ns` on a signed link without one state of it
    /// echoing this run: from then on its states echoing 0 no longer count,
    /// so it is a replay of a run's first states, or no robot of this page.
    pub fn unanswered(&self, now_ns: u64) -> bool {
        self.signed
            && !self.echoed
            && self
                .sent
                .is_some_and(|(_, first)| now_ns > first + self.grace_ns)
    }

    /// Decides on a state of `peer` echoing `echo` that arrived at `at_ns`.
    pub fn check(&mut self, peer: Peer, echo: u64, at_ns: u64) -> Result<(), Unbound> {
        if echo == self.run {
            if self.sent.is_some_and(|(p, _)| p == peer) {
                self.echoed = true;
            }
            return Ok(());
        }
        if echo != 0 {
            return Err(Unbound::OtherRun(echo));
        }
        match self.sent {
            Some((p, first)) if self.signed && p == peer && at_ns > first + self.grace_ns => {
                Err(Unbound::Unechoed)
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{RunBinding, Unbound};
    use crate::link::session::Peer;

    fn peer(port: u16, session: u64) -> Peer {
        Peer::local(port, session)
    }

    #[test]
    fn another_runs_nonce_is_refused_and_0_only_until_the_grace_after_the_first_input() {
        let (a, b) = (peer(1, 11), peer(2, 22));
        let mut r = RunBinding::new(0xd2, 10, true);
        assert_eq!(r.check(a, 0xd1, 100), Err(Unbound::OtherRun(0xd1)));
        assert_eq!(r.check(a, 0, 100), Ok(()), "no input sent yet");
        r.sending(a, 200);
        r.sending(a, 205);
        assert_eq!(r.check(a, 0, 210), Ok(()), "in flight: within the grace");
        assert_eq!(r.check(a, 0, 211), Err(Unbound::Unechoed));
        assert_eq!(r.check(a, 0xd2, 211), Ok(()));
        assert_eq!(r.check(a, 0xd1, 211), Err(Unbound::OtherRun(0xd1)));
        // Another session has not been sent anything: it may start (the
        // session lock decides whether it gets the link).
        assert_eq!(r.check(b, 0, 300), Ok(()));
        r.sending(b, 300);
        assert_eq!(r.check(b, 0, 311), Err(Unbound::Unechoed));
    }

    #[test]
    fn a_signed_session_that_never_echoes_the_run_is_unanswered_after_the_grace() {
        let (a, b) = (peer(1, 11), peer(2, 22));
        let mut r = RunBinding::new(0xd2, 10, true);
        assert!(!r.unanswered(1_000), "no input sent");
        r.sending(a, 200);
        assert!(!r.unanswered(210), "within the grace");
        assert!(r.unanswered(211));
        // Another session: its own grace, and one echo answers for good.
        r.sending(b, 300);
        assert!(!r.unanswered(305));
        assert_eq!(r.check(b, 0xd2, 305), Ok(()));
        assert!(!r.unanswered(10_000));
        // An echo from another session answers nothing for b's.
        r.sending(a, 400);
        assert_eq!(r.check(b, 0xd2, 401), Ok(()));
        assert!(r.unanswered(411));
        // Unsigned, a session is never unanswered: 0 always counts there.
        let mut u = RunBinding::new(0xd2, 10, false);
        u.sending(a, 200);
        assert!(!u.unanswered(10_000));
    }

    #[test]
    fn unsigned_a_state_echoing_0_is_taken_but_never_another_runs() {
        let a = peer(1, 11);
        let mut r = RunBinding::new(0xd2, 10, false);
        r.sending(a, 200);
        assert_eq!(r.check(a, 0, 1_000), Ok(()));
        assert_eq!(r.check(a, 0xd1, 1_000), Err(Unbound::OtherRun(0xd1)));
    }
}
