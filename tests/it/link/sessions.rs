//! One robot session holds the link: an intruder numbering higher from
//! another port is refused and counted while the robot lives and adopted
//! only after its silence; an old datagram replayed during a pause is
//! refused by its seq and stamp however long the pause; a robot whose
//! numbers fall is lost, not half heard. Robots written from the page.

use super::{UNICYCLE, csv, external_config, free_port, input_v3, scratch, state_v3};
use crate::daemon::RT_LOCK;
use crate::run_assert::{WithRobot, assert_run};
use rhcd::config::{Config, raw::Overrides};
use rhcd::os::clock;
use rhcd::rt::{self, RunOptions, Summary};
use std::net::UdpSocket;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A socket of a hand-made robot, connected to the daemon on `port`.
pub(super) fn socket(port: u16) -> UdpSocket {
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.connect(("127.0.0.1", port)).unwrap();
    s.set_nonblocking(true).unwrap();
    s
}

/// The inputs waiting on `s`: (flags, robot_session, u).
pub(super) fn inputs(s: &UdpSocket) -> Vec<(u16, u64, Vec<f64>)> {
    let mut buf = [0u8; 256];
    let mut got = Vec::new();
    while let Ok(len) = s.recv(&mut buf) {
        let (flags, _, robot, _, _, u) = input_v3(&buf[..len], 2);
        got.push((flags, robot, u));
    }
    got
}

/// The daemon of config/external.toml holding its robot at rest at x =
/// 0.5, for `seconds`, in this process; returns its summary and record.
pub(super) fn run_daemon(name: &str, port: u16, seconds: f64) -> (Summary, PathBuf) {
    let dir = scratch(name);
    let config = external_config(
        &dir,
        port,
        "waypoints = [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]]",
        "waypoints = [[0.75, 0.0]]",
    );
    let text = std::fs::read_to_string(config).unwrap();
    let cfg = Config::parse(&text, "external+", &Overrides::default()).unwrap();
    let record = dir.join("daemon.csv");
    let opts = RunOptions {
        duration: Some(seconds),
        record: Some(record.clone()),
        ..Default::default()
    };
    let summary = rt::run(&cfg, &opts, Arc::new(AtomicBool::new(false))).unwrap();
    (summary, record)
}

pub(super) fn at_rest(y: f64) -> [f64; 5] {
    [0.5, y, 0.0, 0.0, 0.0]
}

#[test]
fn an_intruder_is_refused_while_the_robot_lives_and_adopted_only_after_its_silence() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let port = free_port();
    let stop = Arc::new(AtomicBool::new(false));
    let robot_gone = Arc::new(AtomicU64::new(u64::MAX));
    let (gone, halt) = (robot_gone.clone(), stop.clone());
    // The robot: 2.5 s of states, then it dies.
    let robot = std::thread::spawn(move || {
        let s = socket(port);
        let (start, mut got, mut late) = (clock::now_ns(), Vec::new(), 0);
        for n in 1..=2500u64 {
            clock::sleep_until(start + n * 1_000_000, 0);
            let now = clock::now_ns();
            late = late.max(now - (start + n * 1_000_000));
            let _ = s.send(&state_v3(
                (UNICYCLE, 2),
                0xa11ce,
                n,
                now,
                &at_rest(0.0),
                None,
            ));
            got.extend(inputs(&s));
        }
        gone.store(clock::now_ns(), Ordering::Relaxed);
        (got, late as f64 / 1e3)
    });
    // The intruder: another port, numbers far higher, another place.
    let intruder = std::thread::spawn(move || {
        let s = socket(port);
        let start = clock::now_ns();
        let (mut sent_alive, mut sent_before, mut got_alive, mut got) = (0, 0, 0, Vec::new());
        for n in 1u64.. {
            if halt.load(Ordering::Relaxed) {
                break;
            }
            clock::sleep_until(start + n * 1_000_000, 0);
            let now = clock::now_ns();
            if n < 200 {
                continue;
            }
            let seq = 1_000_000 + n;
            let _ = s.send(&state_v3(
                (UNICYCLE, 2),
                0xb0b,
                seq,
                now,
                &at_rest(0.3),
                None,
            ));
            let alive = now < robot_gone.load(Ordering::Relaxed);
            sent_alive += u64::from(alive);
            sent_before += u64::from(got.is_empty());
            let new = inputs(&s);
            got_alive += if alive { new.len() } else { 0 };
            got.extend(new);
        }
        (sent_alive, sent_before, got_alive, got)
    });
    let (summary, record) = run_daemon("intruder", port, 4.0);
    stop.store(true, Ordering::Relaxed);
    let (mine, robot_late_us) = robot.join().unwrap();
    // The robot's worst wake-up goes with the summary into a failure.
    let evidence = WithRobot(&summary, robot_late_us);
    let (sent_alive, sent_before, got_alive, theirs) = intruder.join().unwrap();

    // While the robot lived, every state of the intruder was refused and
    // counted, and it got no input; the robot got them all.
    assert_eq!(got_alive, 0, "inputs to the intruder while the robot lived");
    assert!(sent_alive > 2000, "{sent_alive}");
    let rejected = summary.rejected_datagrams;
    assert_run!(
        evidence,
        rejected >= sent_alive && rejected < sent_before,
        "{rejected} refused, {sent_alive} sent while the robot lived, {sent_before} before its first input"
    );
    assert!(mine.len() > 2000, "{}", mine.len());
    assert!(mine.iter().all(|(_, robot, _)| *robot == 0xa11ce));
    // The robot's death is one loss; then the intruder, now the only
    // robot, is adopted: STOP first (carrying zeros), then control.
    assert_run!(evidence, summary.link_losses == 1);
    assert_run!(evidence, summary.safety_trips == 1);
    assert!(theirs.iter().all(|(_, robot, _)| *robot == 0xb0b));
    assert!(
        theirs.iter().any(|(flags, ..)| flags & 1 == 1),
        "STOP to the new robot"
    );
    assert!(
        theirs
            .iter()
            .filter(|(flags, ..)| flags & 1 == 1)
            .all(|(_, _, u)| u.iter().all(|&v| v == 0.0)),
        "a STOP carries zeros"
    );
    assert!(
        theirs
            .iter()
            .any(|(flags, _, u)| flags & 1 == 0 && u[0] != 0.0)
    );
    // The controlled state was the robot's, then the intruder's: one change.
    let (_, rows) = csv(&record);
    let flips = rows.windows(2).filter(|w| w[0][2] != w[1][2]).count();
    assert_eq!(
        flips, 1,
        "the controlled state changed robots {flips} times"
    );
    assert!(rows[0][2] == 0.0 && rows.last().unwrap()[2] == 0.3);
}

#[test]
fn old_datagrams_replayed_during_a_pause_are_refused_and_control_goes_on() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let port = free_port();
    let stop = Arc::new(AtomicBool::new(false));
    let halt = stop.clone();
    let robot = std::thread::spawn(move || {
        let (s, copier) = (socket(port), socket(port));
        let (start, mut saved, mut replays, mut after, mut late) =
            (clock::now_ns(), Vec::new(), 0, Vec::new(), 0);
        for n in 1u64.. {
            if halt.load(Ordering::Relaxed) {
                break;
            }
            clock::sleep_until(start + n * 1_000_000, 0);
            let now = clock::now_ns();
            late = late.max(now - (start + n * 1_000_000));
            // At rest at y = 0, then moved to y = 0.1 from 0.5 s on.
            let y = if n < 500 { 0.0 } else { 0.1 };
            let d = state_v3((UNICYCLE, 2), 0x5e551, n, now, &at_rest(y), None);
            if (100..120).contains(&n) {
                saved.push(d.clone());
            }
            if (1000..1030).contains(&n) {
                // A 30 ms pause, during which old datagrams are replayed, as
                // they were and from another port.
                let old = &saved[(n % 20) as usize];
                let _ = s.send(old);
                let _ = copier.send(old);
                replays += 1;
            } else {
                let _ = s.send(&d);
            }
            let got = inputs(&s);
            if n > 1030 {
                after.extend(got);
            }
        }
        (replays, after, late as f64 / 1e3)
    });
    let (summary, record) = run_daemon("replay", port, 3.0);
    stop.store(true, Ordering::Relaxed);
    let (replays, after, robot_late_us) = robot.join().unwrap();
    // The robot's worst wake-up goes with the summary into a failure.
    let evidence = WithRobot(&summary, robot_late_us);
    assert_eq!(replays, 30);
    assert_run!(evidence, summary.out_of_order == replays);
    assert_run!(evidence, summary.rejected_datagrams == replays);
    // The pause is a loss (no fresh state), and none of the old states
    // reached the controller: after the first y = 0.1, never y = 0 again.
    assert_run!(evidence, summary.link_losses == 1);
    let (_, rows) = csv(&record);
    let moved = rows.iter().position(|r| r[2] == 0.1).expect("the move");
    assert!(
        rows[moved..].iter().all(|r| r[2] == 0.1),
        "an old state was used"
    );
    // Control went on after the pause.
    assert!(
        after
            .iter()
            .any(|(flags, _, u)| flags & 1 == 0 && u[0] != 0.0)
    );
}

#[test]
fn a_robot_whose_numbers_fall_is_lost_and_not_half_heard() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let port = free_port();
    let stop = Arc::new(AtomicBool::new(false));
    let halt = stop.clone();
    let robot = std::thread::spawn(move || {
        let s = socket(port);
        let (start, mut sent) = (clock::now_ns(), 0u64);
        for n in 1u64.. {
            if halt.load(Ordering::Relaxed) {
                break;
            }
            clock::sleep_until(start + n * 1_000_000, 0);
            let now = clock::now_ns();
            let _ = s.send(&state_v3(
                (UNICYCLE, 2),
                0xfa11,
                1_000_000 - n,
                now,
                &at_rest(0.0),
                None,
            ));
            sent += 1;
            inputs(&s);
        }
        sent
    });
    let (summary, _) = run_daemon("falling", port, 1.5);
    stop.store(true, Ordering::Relaxed);
    let sent = robot.join().unwrap();
    // The first state is taken, every later one refused: the link is lost
    // once, for good, instead of one state in ten being used.
    assert_run!(summary, summary.link_losses == 1);
    assert_run!(summary, summary.out_of_order + 100 >= sent, "{sent} sent");
}
