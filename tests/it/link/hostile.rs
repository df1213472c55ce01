//! A robot written from the protocol page alone, at rest, that sends the
//! daemon every kind of bad datagram between its good states: each is
//! counted and none reaches the controller, and the fast thread still never
//! allocates.

use super::{UNICYCLE, csv, external_config, free_port, scratch, state_v3};
use crate::alloc_counter;
use crate::daemon::RT_LOCK;
use rhcd::config::{Config, raw::Overrides};
use rhcd::link::protocol::Wire;
use rhcd::os::clock;
use rhcd::rt::{self, RunOptions};
use std::net::UdpSocket;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A state datagram of the robot's session, laid out by hand from the
/// protocol page.
fn state_bytes(seq: u64, stamp: u64, x: [f64; 5]) -> Vec<u8> {
    state_v3((UNICYCLE, 2), 0x5eed, seq, stamp, &x, None)
}

static LINK_WARM: [AtomicU64; 2] = [AtomicU64::new(u64::MAX), AtomicU64::new(0)];
static LINK_END: [AtomicU64; 2] = [AtomicU64::new(u64::MAX), AtomicU64::new(u64::MAX)];

fn watch_link_allocations(tick: u64) {
    let (a, f) = alloc_counter::this_thread();
    if tick == 1_500 {
        LINK_WARM[0].store(a, Ordering::Relaxed);
        LINK_WARM[1].store(f, Ordering::Relaxed);
    }
    if tick >= 1_500 {
        LINK_END[0].store(a, Ordering::Relaxed);
        LINK_END[1].store(f, Ordering::Relaxed);
    }
}

/// A robot at rest at `at`, written from the protocol page: a state a tick
/// on absolute deadlines, and after each good one a volley of bad ones.
/// Returns the `answers` of every input it received.
fn hostile_robot(daemon: u16, stop: &AtomicBool) -> (Vec<u64>, u64, u64) {
    let good = UdpSocket::bind("127.0.0.1:0").unwrap();
    good.connect(("127.0.0.1", daemon)).unwrap();
    good.set_nonblocking(true).unwrap();
    // 127.0.0.2 is loopback too, but not in link.allow.
    let stranger = UdpSocket::bind("127.0.0.2:0").unwrap();
    let at = [0.5, 0.0, 0.0, 0.0, 0.0];
    let marked = [100.0, 100.0, 0.0, 0.0, 0.0];
    let (mut answers, mut bad, mut stale) = (Vec::new(), 0, 0);
    let start = clock::now_ns();
    let mut buf = [0u8; 256];
    let wire = Wire::new("unicycle", 5, 2, None);
    for n in 1u64.. {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        clock::sleep_until(start + n * 1_000_000, 0);
        let now = clock::now_ns();
        // Before the daemon binds, a send may fail: the robot goes on.
        let _ = good.send(&state_bytes(10 * n, now, at));
        // Bad volleys from 0.2 s to 4 s, well inside the daemon's 5 s.
        if (200..4000).contains(&n) && n % 10 == 0 {
            let mut short = state_bytes(10 * n + 1, now, marked);
            short.pop();
            let mut magic = state_bytes(10 * n + 2, now, marked);
            magic[3] = b'U';
            // A robot of version 1.
            let mut version = state_bytes(10 * n + 3, now, marked);
            version[4] = 1;
            let mut flags = state_bytes(10 * n + 4, now, marked);
            flags[6] = 1;
            let nan = state_bytes(10 * n + 5, now, [f64::NAN, 0.0, 0.0, 0.0, 0.0]);
            let inf = state_bytes(10 * n + 6, now, [0.0, 0.0, 0.0, f64::INFINITY, 0.0]);
            let mut long = state_bytes(10 * n + 7, now, marked);
            long.extend([0u8; 8]);
            for d in [short, magic, version, flags, nan, inf, long] {
                good.send(&d).unwrap();
                bad += 1;
            }
            stranger
                .send_to(&state_bytes(10 * n + 8, now, marked), ("127.0.0.1", daemon))
                .unwrap();
            bad += 1;
            // A duplicate and a reordered (older) state.
            good.send(&state_bytes(10 * n, now, marked)).unwrap();
            good.send(&state_bytes(10 * n - 5, now, marked)).unwrap();
            stale += 2;
        }
        while let Ok(len) = good.recv(&mut buf) {
            let d = wire
                .decode_input::<2>(&buf[..len])
                .expect("the daemon's inputs are valid");
            answers.push(d.answers);
        }
    }
    (answers, bad, stale)
}

#[test]
fn hostile_datagrams_are_counted_never_applied_and_the_fast_thread_never_allocates() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let port = free_port();
    let dir = scratch("hostile");
    // Hold the robot where it is: one waypoint at its position.
    let config = external_config(
        &dir,
        port,
        "waypoints = [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]]",
        "waypoints = [[0.75, 0.0]]",
    );
    let text = std::fs::read_to_string(config).unwrap();
    let cfg = Config::parse(&text, "external+", &Overrides::default()).unwrap();
    let record = dir.join("daemon.csv");
    let stop = Arc::new(AtomicBool::new(false));
    let robot_stop = stop.clone();
    let robot = std::thread::spawn(move || hostile_robot(port, &robot_stop));
    let opts = RunOptions {
        duration: Some(5.0),
        record: Some(record.clone()),
        hook: Some(watch_link_allocations),
        ..Default::default()
    };
    let summary = rt::run(&cfg, &opts, Arc::new(AtomicBool::new(false))).unwrap();
    stop.store(true, Ordering::Relaxed);
    let (answers, bad, stale) = robot.join().unwrap();

    assert_eq!(summary.rejected_datagrams, bad, "{summary:?}");
    assert_eq!(bad, 8 * 380);
    assert_eq!(summary.out_of_order, stale, "{summary:?}");
    assert_eq!(summary.safety_trips, 0, "{summary:?}");
    // Only good states were answered (their seq is a multiple of 10) …
    assert!(answers.len() > 4000, "{}", answers.len());
    assert!(
        answers.iter().all(|a| a % 10 == 0),
        "a bad state was answered"
    );
    // … and none of the marked values reached the controller.
    let (_, rows) = csv(&record);
    assert!(
        rows.iter()
            .all(|r| r[1] == 0.5 && r[2] == 0.0 && r[4].is_finite())
    );
    let (a0, f0) = (
        LINK_WARM[0].load(Ordering::Relaxed),
        LINK_WARM[1].load(Ordering::Relaxed),
    );
    let (a1, f1) = (
        LINK_END[0].load(Ordering::Relaxed),
        LINK_END[1].load(Ordering::Relaxed),
    );
    assert_ne!(a0, u64::MAX, "the fast loop reached tick 1500");
    assert_eq!(
        (a1 - a0, f1 - f0),
        (0, 0),
        "allocations and frees on the fast thread"
    );
    let _ = std::fs::remove_dir_all(dir);
}
