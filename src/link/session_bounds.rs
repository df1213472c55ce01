//! The lock's bound on a session's numbers, giving a session up, and a
//! stall of the reader.

use super::{Admit, Peer, SEQ_FLOOR, SEQ_PER_TICK, SessionLock};

#[test]
fn a_seq_leaping_past_the_bound_is_refused_and_the_real_numbers_go_on() {
    let (a, b) = (Peer::local(1, 11), Peer::local(2, 22));
    // Ticks of 10 ns; another session may take the link after 100.
    let mut s = SessionLock::clocked(100, 50).with_seq_bound(10);
    assert_eq!(s.admit(a, 1, 1_000, 0), Admit::Opened { replaced: None });
    assert_eq!(s.admit(a, 2, 1_010, 10), Admit::Fresh);
    assert_eq!(s.admit(a, 1 << 62, 1_011, 11), Admit::Leap);
    assert_eq!(
        s.admit(a, 3, 1_020, 20),
        Admit::Fresh,
        "the real one after it"
    );
    // At 25, 5 since the newest taken (no whole tick): the floor.
    assert_eq!(s.admit(a, 3 + SEQ_FLOOR + 1, 1_025, 25), Admit::Leap);
    assert_eq!(s.admit(a, 3 + SEQ_FLOOR, 1_025, 25), Admit::Fresh);
    // States lost for 5 ticks: the bound grows with the time since.
    let n = 3 + SEQ_FLOOR;
    let most = n + SEQ_FLOOR + 5 * SEQ_PER_TICK;
    assert_eq!(s.admit(a, most + 1, 1_075, 75), Admit::Leap);
    assert_eq!(s.admit(a, most, 1_075, 75), Admit::Fresh);
    // Leaps are no sign of life: after the robot's silence another
    // session takes the link however many leaps came meanwhile.
    for t in [100, 150, 176] {
        assert_eq!(s.admit(a, u64::MAX, 1_000 + t, t), Admit::Leap);
    }
    assert_eq!(s.admit(b, 1, 1, 176), Admit::Opened { replaced: Some(a) });
}

#[test]
fn without_the_bound_any_growth_is_taken() {
    let a = Peer::local(1, 11);
    let mut s = SessionLock::clocked(100, 50);
    assert_eq!(s.admit(a, 1, 1_000, 0), Admit::Opened { replaced: None });
    assert_eq!(s.admit(a, 1 << 62, 1_001, 1), Admit::Fresh);
}

#[test]
fn a_session_given_up_frees_the_link_and_is_never_taken_back() {
    let (a, b) = (Peer::local(1, 11), Peer::local(2, 22));
    let mut s = SessionLock::new(100);
    assert_eq!(s.admit(a, 1, 1, 0), Admit::Opened { replaced: None });
    assert!(!s.silent(100), "100 is no more than the gap");
    assert!(s.silent(101));
    assert_eq!(s.give_up(), Some(a));
    assert_eq!((s.peer(), s.silent(200), s.give_up()), (None, false, None));
    assert_eq!(s.admit(a, 2, 2, 31), Admit::Retired);
    // No silence to wait for: the link is free at once.
    assert_eq!(s.admit(b, 1, 1, 32), Admit::Opened { replaced: None });
}

#[test]
fn a_stall_of_this_end_is_not_the_sessions_silence() {
    let (a, b) = (Peer::local(1, 11), Peer::local(2, 22));
    let mut s = SessionLock::new(10);
    assert_eq!(s.admit(a, 1, 1, 100), Admit::Opened { replaced: None });
    // This end stopped from 101 to 200; b's datagrams arrived meanwhile,
    // a's did not. Read at 200, they find a silent only since then.
    s.resumed(200);
    assert_eq!(s.admit(b, 1, 150, 150), Admit::Foreign);
    assert_eq!(s.admit(b, 2, 199, 199), Admit::Foreign);
    assert!(!s.silent(210));
    assert_eq!(s.admit(b, 3, 210, 210), Admit::Foreign, "10 is no gap");
    // a speaks again: its session goes on.
    assert_eq!(s.admit(a, 2, 205, 205), Admit::Fresh);
    // Silent for the gap after that, it may be replaced.
    assert_eq!(s.admit(b, 4, 216, 216), Admit::Opened { replaced: Some(a) });
}
