//! A stall of the daemon itself is not its robot's silence: the daemon
//! (the binary, in its own process) is stopped with SIGSTOP for 250 ms while
//! its robot and an intruder both go on sending, and continued. The states
//! queued meanwhile are timed by their arrival, so the robot's, queued
//! between the intruder's, keep its session alive.

use super::{UNICYCLE, daemon, external_config, finish, free_port, input_v3, scratch, state_v3};
use crate::daemon::RT_LOCK;
use crate::lifecycle::signal;
use rhcd::os::clock;
use std::net::UdpSocket;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A hand-made robot's socket, connected to the daemon on `port`.
fn socket(port: u16) -> UdpSocket {
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.connect(("127.0.0.1", port)).unwrap();
    s.set_nonblocking(true).unwrap();
    s
}

/// The robot sessions of the inputs waiting on `s`.
fn inputs(s: &UdpSocket) -> Vec<u64> {
    let mut buf = [0u8; 256];
    let mut got = Vec::new();
    while let Ok(len) = s.recv(&mut buf) {
        got.push(input_v3(&buf[..len], 2).2);
    }
    got
}

/// Sends a state a millisecond from `first` on, until `stop`, as session
/// `session` numbering from `base`, none while the clock is before `quiet`
/// (ns); returns the inputs it got, and how many of them came after `after`
/// (ns, 0: not yet known) once it is set. Its first input sets `heard` to 0.
fn sender(
    port: u16,
    (session, base, first): (u64, u64, u64),
    stop: Arc<AtomicBool>,
    after: Arc<AtomicU64>,
    (quiet, heard): (Arc<AtomicU64>, Arc<AtomicU64>),
) -> std::thread::JoinHandle<(Vec<u64>, usize)> {
    std::thread::spawn(move || {
        let s = socket(port);
        let start = clock::now_ns();
        let (mut got, mut late) = (Vec::new(), 0);
        for n in first.. {
            if stop.load(Ordering::Relaxed) {
                break;
            }
            clock::sleep_until(start + n * 1_000_000, 0);
            let now = clock::now_ns();
            let x = [0.5, 0.0, 0.0, 0.0, 0.0];
            if now < quiet.load(Ordering::Relaxed) {
                continue;
            }
            let _ = s.send(&state_v3((UNICYCLE, 2), session, base + n, now, &x, None));
            let new = inputs(&s);
            if !new.is_empty() {
                heard.store(0, Ordering::Relaxed);
            }
            let a = after.load(Ordering::Relaxed);
            if a != 0 && now > a {
                late += new.len();
            }
            got.extend(new);
        }
        (got, late)
    })
}

/// When the robot sends nothing around the stall.
enum Quiet {
    /// Its states of the stall's first 5 ms are lost.
    FirstFiveMs,
    /// Nothing from just before the stall until 10 ms after it.
    Through,
}

/// A robot and an intruder (another port, numbers far higher, from 0.3 s
/// on) both send while the daemon is stopped for 250 ms and continued; the
/// robot must keep its session: no input to the intruder, over 1000 to the
/// robot from 0.2 s after the stall on (1.3 s of ticks), never adopted.
fn stall_beside_an_intruder(name: &str, quiet_when: Quiet) {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch(name);
    let port = free_port();
    // Silence is twice the sample age: 100 ms here, so that the test's own
    // robot thread, on a busy machine, is not late by that much (at the
    // default 20 ms it was once, and its session went to the intruder),
    // while the daemon's stall of 250 ms is longer.
    let config = external_config(
        &dir,
        port,
        "\n[link]\n",
        "\n[safety]\nmax_sample_age = 0.05\n\n[link]\n",
    );
    let d = daemon(&config, "4", &dir.join("daemon.csv"));
    std::thread::sleep(std::time::Duration::from_millis(300));
    let stop = Arc::new(AtomicBool::new(false));
    let resumed = Arc::new(AtomicU64::new(0));
    let quiet = Arc::new(AtomicU64::new(0));
    // The intruder is quiet until the robot's first input: on a busy host
    // the daemon was once slower to bind than the 0.3 s below, and took the
    // intruder's state, the first it read, before the robot's.
    let robot_heard = Arc::new(AtomicU64::new(u64::MAX));
    let robot = sender(
        port,
        (0xa11ce, 0, 1),
        stop.clone(),
        resumed.clone(),
        (quiet.clone(), robot_heard.clone()),
    );
    let unused = Arc::new(AtomicU64::new(0));
    let intruder = sender(
        port,
        (0xb0b, 1_000_000, 300),
        stop.clone(),
        resumed.clone(),
        (robot_heard, unused),
    );
    std::thread::sleep(std::time::Duration::from_millis(1500));
    quiet.store(
        match quiet_when {
            Quiet::FirstFiveMs => clock::now_ns() + 5_000_000,
            Quiet::Through => u64::MAX,
        },
        Ordering::Relaxed,
    );
    signal(&d, libc::SIGSTOP);
    std::thread::sleep(std::time::Duration::from_millis(250));
    signal(&d, libc::SIGCONT);
    if let Quiet::Through = quiet_when {
        quiet.store(clock::now_ns() + 10_000_000, Ordering::Relaxed);
    }
    resumed.store(clock::now_ns() + 200_000_000, Ordering::Relaxed);
    std::thread::sleep(std::time::Duration::from_millis(1500));
    stop.store(true, Ordering::Relaxed);
    let (mine, mine_late) = robot.join().unwrap();
    let (theirs, _) = intruder.join().unwrap();
    let log = finish(d, 20.0);
    assert!(
        theirs.is_empty(),
        "{} inputs to the intruder: {log}",
        theirs.len()
    );
    assert!(mine.iter().all(|&s| s == 0xa11ce));
    assert!(
        mine_late > 1000,
        "{mine_late} inputs after the stall: {log}"
    );
    assert!(
        !log.contains("robot session 0x0000000000000b0b"),
        "adopted: {log}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_robot_keeps_its_session_through_a_stall_of_the_daemon_beside_an_intruder() {
    // The stall is two and a half times the 100 ms after which another
    // session may take the link. The robot's states of its first 5 ms are
    // lost (well under those 100 ms), so that the intruder's are the first
    // queued: timed by their reading, the first of them after the stall
    // finds the robot silent for 250 ms (a daemon that timed them so, with a
    // 100 ms stall and the default 20 ms, handed the intruder the session in
    // 3 runs of 3 of this test; 1 of 3 without the lost 5 ms).
    stall_beside_an_intruder("stall", Quiet::FirstFiveMs);
}

#[test]
fn a_robot_silent_through_a_stall_of_the_daemon_keeps_its_session_beside_an_intruder() {
    // The intruder's states, queued during the stall, arrived when the
    // robot had been silent for up to 250 ms, more than the 100 ms after
    // which another session may take the link. But the daemon could hear
    // nobody while it was stopped: the robot's silence counts from when it
    // reads again.
    stall_beside_an_intruder("stall-silent", Quiet::Through);
}
