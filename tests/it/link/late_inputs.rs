//! Inputs held on the way and released late are refused by the robots that
//! follow the page: `rhcd plant` and docs/minimal_robot.py each against a
//! daemon of our own, laid out by hand from the page, that answers every
//! state at once with a fresh input, then for half a second with inputs
//! echoing the stamp of a state 0.4 s old (as a process on the path that
//! holds them would deliver them), then fresh again; and, in the same way,
//! answers to states the robot never sent (what a state forged in its name
//! on a link without a key brings back).

use super::minimal::{double_integrator_config, python_robot};
use super::runs::counted;
use super::{column, csv, finish, robot, scratch};
use crate::daemon::RT_LOCK;
use rhcd::link::protocol::model_id;
use rhcd::os::clock;
use std::net::UdpSocket;

const KEY: &[u8] = b"a third key, of thirty-two bytes";
/// The held inputs' push (u1): applied, it would show in the robot's speed.
const HELD_U: f64 = -3.0;
/// How old the state a held input answers is, ns.
const HELD_NS: u64 = 400_000_000;

/// A signed version-3 input of run 0xd00d for `robot`, laid out by offset
/// from the page, with a timeout of 1 s (the robots cap it at their own).
fn input(robot: u64, seq: u64, answers: u64, stamp: u64, u: [f64; 2]) -> Vec<u8> {
    let mut b = Vec::with_capacity(104);
    b.extend(b"RHCU");
    for v in [3u16, 2, 4, 2] {
        b.extend(v.to_le_bytes());
    }
    b.extend(0u32.to_le_bytes());
    b.extend(model_id("double_integrator").to_le_bytes());
    for v in [0xd00d, robot, seq, answers, stamp, 1_000_000_000] {
        b.extend(v.to_le_bytes());
    }
    for v in u {
        b.extend(v.to_le_bytes());
    }
    let tag = rhcd::link::mac::Mac::from_key(KEY).tag(&b);
    b.extend(tag);
    b
}

/// What our daemon saw and sent: each state (arrival ns, seq, x) and how
/// many held inputs it sent.
struct Seen {
    states: Vec<(u64, u64, [f64; 4])>,
    held: u64,
    /// When the held phase began and ended, on our clock.
    phase: (u64, u64),
}

/// Our daemon on `s` for 2.5 s from the first state: u = (1, 0) fresh for
/// 1 s, held inputs of [`HELD_U`] for 0.5 s, then u = (0, 1) fresh.
/// With `forged`, the held phase's inputs answer instead a state the robot
/// never sent: numbered 60 above its newest, stamped 0.4 s after it (what
/// the daemon sends back to a state forged in the robot's name).
fn serve(s: &UdpSocket, forged: bool) -> Seen {
    let mut buf = [0u8; 256];
    let (mut seen, mut seq, mut first) = (
        Seen {
            states: Vec::new(),
            held: 0,
            phase: (0, 0),
        },
        0,
        None,
    );
    let mut stamps: Vec<(u64, u64, u64)> = Vec::new(); // (arrival, seq, stamp)
    loop {
        let Ok((len, from)) = s.recv_from(&mut buf) else {
            if first.is_some_and(|f| clock::now_ns() > f + 2_500_000_000) {
                return seen;
            }
            std::thread::sleep(std::time::Duration::from_micros(200));
            continue;
        };
        let now = clock::now_ns();
        let u64_at = |at: usize| u64::from_le_bytes(buf[at..at + 8].try_into().unwrap());
        assert_eq!((&buf[0..4], len), (&b"RHCS"[..], 64 + 32 + 16));
        let (session, state_seq, stamp) = (u64_at(24), u64_at(40), u64_at(48));
        let x = [0, 1, 2, 3].map(|i| f64::from_bits(u64_at(64 + 8 * i)));
        seen.states.push((now, state_seq, x));
        stamps.push((now, state_seq, stamp));
        let t = now - *first.get_or_insert(now);
        seq += 1;
        let d = if forged && (1_000_000_000..1_500_000_000).contains(&t) {
            seen.held += 1;
            seen.phase = (if seen.phase.0 == 0 { now } else { seen.phase.0 }, now);
            input(session, seq, state_seq + 60, stamp + HELD_NS, [HELD_U, 0.0])
        } else if (1_000_000_000..1_500_000_000).contains(&t) {
            // The newest state at least 0.4 s old, and its stamp echoed.
            let &(_, old_seq, old_stamp) = stamps
                .iter()
                .rev()
                .find(|(at, ..)| now - at >= HELD_NS)
                .unwrap();
            seen.held += 1;
            seen.phase = (if seen.phase.0 == 0 { now } else { seen.phase.0 }, now);
            input(session, seq, old_seq, old_stamp, [HELD_U, 0.0])
        } else {
            let u = if t < 1_000_000_000 {
                [1.0, 0.0]
            } else {
                [0.0, 1.0]
            };
            input(session, seq, state_seq, stamp, u)
        };
        let _ = s.send_to(&d, from);
    }
}

/// A socket for our daemon, the config of the robot's side on its port.
fn our_daemon(name: &str) -> (UdpSocket, std::path::PathBuf, String) {
    let dir = scratch(name);
    let key = dir.join("link.key");
    std::fs::write(&key, KEY).unwrap();
    super::key_file::owner_only(&key);
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.set_nonblocking(true).unwrap();
    let port = s.local_addr().unwrap().port();
    let config = double_integrator_config(&dir, port, key.to_str().unwrap());
    (s, dir, config)
}

#[test]
fn rhcd_plant_refuses_inputs_held_on_the_way_and_applies_fresh_ones() {
    // Every held input refused as late, each counted (a fresh one delayed
    // past the 20 ms limit by a busy host would be counted too).
    plant_refuses(false, "late_inputs", "it answers a state measured");
}

#[test]
fn rhcd_plant_refuses_answers_to_states_it_never_sent() {
    plant_refuses(
        true,
        "rejected_datagrams",
        "it answers a state this robot never sent",
    );
}

/// `rhcd plant` against our daemon: every input of the held phase (held,
/// or with `forged` an answer to a forged state) counted in `counter` and
/// the first logged saying `why`, none applied, the fresh ones applied.
fn plant_refuses(forged: bool, counter: &str, why: &str) {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (s, dir, config) = our_daemon(if forged { "forged-plant" } else { "late-plant" });
    let record = dir.join("robot.csv");
    let r = robot(std::path::Path::new(&config), "3", &record);
    let seen = serve(&s, forged);
    let log = finish(r, 20.0);
    let refused = counted(&log, counter);
    assert!(seen.held > 50, "{} held inputs sent", seen.held);
    assert!(
        refused >= seen.held,
        "{refused} {counter} of {} held: {log}",
        seen.held
    );
    assert!(log.contains(&format!("an input refused: {why}")), "{log}");
    let (header, rows) = csv(&record);
    let u1 = column(&header, "u1");
    let u2 = column(&header, "u2");
    assert!(
        rows.iter().all(|r| r[u1] != HELD_U),
        "a held input was applied"
    );
    // The fresh ones before and after were applied, most ticks of each.
    let pushed = |col: usize| rows.iter().filter(|r| r[col] == 1.0).count();
    assert!(
        pushed(u1) > 100 && pushed(u2) > 100,
        "{} then {} ticks",
        pushed(u1),
        pushed(u2)
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_pages_minimal_robot_refuses_inputs_held_on_the_way_and_applies_fresh_ones() {
    minimal_refuses(false);
}

#[test]
fn the_pages_minimal_robot_refuses_answers_to_states_it_never_sent() {
    minimal_refuses(true);
}

/// docs/minimal_robot.py against our daemon: the held phase's inputs (held,
/// or with `forged` answers to a forged state) never applied, the fresh
/// ones applied.
fn minimal_refuses(forged: bool) {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (s, dir, _config) = our_daemon(if forged {
        "forged-minimal"
    } else {
        "late-minimal"
    });
    let port = s.local_addr().unwrap().port();
    let key = dir.join("link.key");
    let robot = python_robot(port, "3", Some(&key));
    let seen = serve(&s, forged);
    let out = robot.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(seen.held > 50, "{} held inputs sent", seen.held);
    // Its speeds, from its own states: px's speed grew under the fresh
    // u1 = 1, did not fall under the held u1 = -3 (applied for the half
    // second, it would have fallen by 1.5 m/s), and py's grew after.
    let vx = |at: u64| seen.states.iter().rfind(|(t, ..)| *t <= at).unwrap().2[1];
    let (from, to) = seen.phase;
    let first = seen.states[0].0;
    assert!(vx(from) > 0.5, "vx {} after 1 s of u1 = 1", vx(from));
    assert!(
        vx(to) >= vx(from) - 1e-9,
        "vx fell from {} to {}: a held input applied",
        vx(from),
        vx(to)
    );
    let vy = seen.states.last().unwrap().2[3];
    assert!(
        vy > 0.5,
        "vy {vy} after 1 s of u2 = 1 ({} s of states)",
        (seen.states.last().unwrap().0 - first) as f64 / 1e9
    );
    let _ = std::fs::remove_dir_all(dir);
}
