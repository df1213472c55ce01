//! A robot's stamps are held to its own clock: one state stamped in 2038
//! is refused (its pose never used) and the real states after it are taken;
//! a step of the robot's clock a second back costs about twice the sample
//! age, not the second. A robot written from the page.

use super::sessions::{at_rest, inputs, run_daemon, socket};
use super::{UNICYCLE, csv, free_port, state_v3};
use crate::daemon::RT_LOCK;
use rhcd::os::clock;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// 2038-01-01 on the Unix epoch, ns.
const YEAR_2038_NS: u64 = 2_145_916_800_000_000_000;

#[test]
fn a_stamp_far_ahead_is_refused_and_a_clock_stepped_back_is_followed_again() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let port = free_port();
    let stop = Arc::new(AtomicBool::new(false));
    let halt = stop.clone();
    let robot = std::thread::spawn(move || {
        let s = socket(port);
        let start = clock::now_ns();
        let mut after_step = Vec::new();
        for n in 1u64.. {
            if halt.load(Ordering::Relaxed) {
                break;
            }
            clock::sleep_until(start + n * 1_000_000, 0);
            let now = clock::now_ns();
            let (stamp, y) = match n {
                // One state stamped in 2038, at another place.
                700 => (YEAR_2038_NS, 0.3),
                // From 1.4 s on, the robot's clock a second back.
                ..1400 => (now + 5_000_000_000, 0.0),
                _ => (now + 4_000_000_000, 0.1),
            };
            let _ = s.send(&state_v3((UNICYCLE, 2), 0x57a, n, stamp, &at_rest(y), None));
            let got = inputs(&s);
            if n > 1600 {
                after_step.extend(got);
            }
        }
        after_step
    });
    let (summary, record) = run_daemon("stamps", port, 3.0);
    stop.store(true, Ordering::Relaxed);
    let after_step = robot.join().unwrap();
    let (_, rows) = csv(&record);
    // The 2038 state's pose never reached the controller.
    assert!(rows.iter().all(|r| r[2] != 0.3), "the forged pose was used");
    // The step's states were followed again: y = 0.1 to the end.
    let moved = rows
        .iter()
        .position(|r| r[2] == 0.1)
        .expect("states after the step");
    assert!(rows[moved..].iter().all(|r| r[2] == 0.1));
    // Refused: the 2038 state, and the step's states for twice the
    // sample age (20 ms of 1 ms states, fewer when the host delays them).
    let refused = summary.out_of_order;
    assert!(
        (2..=40).contains(&refused),
        "{refused} refused: {summary:?}"
    );
    assert_eq!(summary.rejected_datagrams, 0, "{summary:?}");
    // The step cost twice the sample age in the safe state (20 ticks), not
    // the second its clock went back; the 2038 state, taken, would have cost
    // every tick after it. (A host that delays the robot's thread adds a few.)
    assert!(summary.safe_ticks < 100, "{summary:?}");
    // And the robot was controlled after it: inputs, not STOPs, for it.
    let driven = after_step
        .iter()
        .filter(|(flags, robot, _)| flags & 1 == 0 && *robot == 0x57a)
        .count();
    assert!(driven > 500, "{driven} inputs after the step: {summary:?}");
}
