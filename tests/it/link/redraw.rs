//! A robot whose session was given up is back in control: `rhcd plant`,
//! stopped (SIGSTOP) for 100 ms while an intruder sends, loses its session
//! to the intruder, and the daemon never takes a given-up session back. With
//! no input for 1 s it draws a new session id, which the daemon takes once
//! the intruder falls silent.

use super::{
    UNICYCLE, column, csv, daemon, external_config, finish, free_port, robot, scratch, state_v3,
};
use crate::daemon::RT_LOCK;
use crate::lifecycle::signal;
use rhcd::os::clock;
use std::net::UdpSocket;
use std::time::Duration;

#[test]
fn a_robot_whose_session_was_given_up_draws_a_new_one_and_is_controlled_again() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("redraw");
    let port = free_port();
    let config = external_config(&dir, port, "", "");
    let d = daemon(&config, "7", &dir.join("daemon.csv"));
    std::thread::sleep(Duration::from_millis(300));
    let r = robot(&config, "6", &dir.join("robot.csv"));
    // The intruder, from 1.5 s to 3.5 s after the robot's start.
    let intruder = std::thread::spawn(move || {
        let s = UdpSocket::bind("127.0.0.1:0").unwrap();
        s.connect(("127.0.0.1", port)).unwrap();
        let start = clock::now_ns();
        for n in 1500..3500u64 {
            clock::sleep_until(start + n * 1_000_000, 0);
            let x = [0.0, 0.3, 0.0, 0.0, 0.0];
            let _ = s.send(&state_v3(
                (UNICYCLE, 2),
                0xb0b,
                n,
                clock::now_ns(),
                &x,
                None,
            ));
        }
    });
    std::thread::sleep(Duration::from_millis(2000));
    signal(&r, libc::SIGSTOP);
    std::thread::sleep(Duration::from_millis(100));
    signal(&r, libc::SIGCONT);
    intruder.join().unwrap();
    let robot_log = finish(r, 20.0);
    let log = finish(d, 20.0);
    // The intruder took the link in the robot's stall...
    assert!(
        log.contains("robot session 0x0000000000000b0b from"),
        "the intruder was not adopted: {log}"
    );
    // ... and the robot, with a new id drawn, was taken after it.
    assert!(
        robot_log.contains("no input for 1 s: robot session"),
        "{robot_log}"
    );
    let adopted = log.matches(" adopted").count();
    assert!(adopted >= 3, "{adopted} sessions adopted: {log}");
    // Driven again over its last second (input fresh, F not zero).
    let (header, rows) = csv(&dir.join("robot.csv"));
    let (f, age) = (column(&header, "F"), column(&header, "input_age"));
    let tail = &rows[rows.len() - 1000..];
    let driven = tail
        .iter()
        .filter(|r| r[f] != 0.0 && r[age] < 0.005)
        .count();
    assert!(
        driven > 800,
        "driven {driven} of the last 1000 ticks: {robot_log}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
