//! One state forged into the robot's own session (its address, port and
//! id) numbered 2⁶² with a normal stamp, on an unsigned link, is refused for
//! its seq leap and counted; the robot's real states after it are taken and
//! answered. A robot written from the page.

use super::sessions::{at_rest, run_daemon, socket};
use super::{UNICYCLE, csv, free_port, input_v3, state_v3};
use crate::daemon::RT_LOCK;
use rhcd::os::clock;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The state at which the forgery goes in: after the first plan (0.2 s
/// of start and a 0.5 s sampling period: config/external.toml's).
const FORGED_AT: u64 = 1_000;

#[test]
fn a_state_numbered_far_above_the_newest_is_refused_and_the_robot_stays_controlled() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let port = free_port();
    let stop = Arc::new(AtomicBool::new(false));
    let halt = stop.clone();
    let robot = std::thread::spawn(move || {
        // One socket: the forged state comes from the robot's own address
        // and port, as a process that can send from them would send it.
        let s = socket(port);
        let start = clock::now_ns();
        let (mut after, mut buf) = (Vec::new(), [0u8; 256]);
        for n in 1u64.. {
            if halt.load(Ordering::Relaxed) {
                break;
            }
            clock::sleep_until(start + n * 1_000_000, 0);
            let now = clock::now_ns();
            let _ = s.send(&state_v3(
                (UNICYCLE, 2),
                0x1ea9,
                n,
                now,
                &at_rest(0.0),
                None,
            ));
            if n == FORGED_AT {
                // Stamped a millisecond on, at another place.
                let forged = state_v3(
                    (UNICYCLE, 2),
                    0x1ea9,
                    1 << 62,
                    now + 1_000_000,
                    &at_rest(0.3),
                    None,
                );
                s.send(&forged).unwrap();
            }
            while let Ok(len) = s.recv(&mut buf) {
                let (flags, _, robot, _, answers, _) = input_v3(&buf[..len], 2);
                if n > FORGED_AT && robot == 0x1ea9 {
                    after.push((flags, answers, n));
                }
            }
        }
        after
    });
    let (summary, record) = run_daemon("seq-leap", port, 3.0);
    stop.store(true, Ordering::Relaxed);
    let after = robot.join().unwrap();
    let (_, rows) = csv(&record);
    // The forged pose never reached the controller.
    assert!(rows.iter().all(|r| r[2] != 0.3), "the forged pose was used");
    // The forged state, and only it, was refused for its numbers.
    assert_eq!(summary.out_of_order, 1, "{summary:?}");
    assert_eq!(summary.rejected_datagrams, 0, "{summary:?}");
    // Inputs went on answering the robot's real states: none answers the
    // forged seq, and (1 ms states for 2 s after it) well over a thousand
    // are inputs, not STOPs.
    assert!(after.iter().all(|&(_, answers, _)| answers < 1 << 62));
    let driven = after
        .iter()
        .filter(|&&(flags, _, _)| flags & 1 == 0)
        .count();
    assert!(
        driven > 1_000,
        "{driven} inputs after the forgery: {summary:?}"
    );
    let newest = after.iter().map(|&(_, answers, _)| answers).max().unwrap();
    assert!(newest > FORGED_AT + 1_000, "the newest answered: {newest}");
    // Taken, it would have cost every tick after it in the safe state; a
    // host that delays the robot's thread may cost a few.
    assert!(summary.safe_ticks < 100, "{summary:?}");
}
