//! A replay of a run's first signed states (echoing 0, so valid in any
//! run) opens a session while the link is free; nobody behind it echoes
//! the run, and the daemon gives it up within four times the sample age of
//! its first input instead of sending it inputs for as long as the run
//! lasts. The page's robot, coming later, is adopted and controlled.

use super::minimal::{double_integrator_config, python_robot};
use super::{finish, free_port, input_v3, scratch, state_v3};
use crate::common::spawn_rhcd;
use crate::daemon::RT_LOCK;
use rhcd::link::protocol::model_id;
use rhcd::os::clock;
use std::net::UdpSocket;
use std::time::Duration;

const KEY: &[u8] = b"another key of thirty-two bytes.";

#[test]
fn a_replayed_start_of_a_run_with_no_robot_behind_it_is_given_up_and_a_robot_is_taken_later() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("replay-start");
    let key = dir.join("link.key");
    std::fs::write(&key, KEY).unwrap();
    super::key_file::owner_only(&key);
    let port = free_port();
    let config = double_integrator_config(&dir, port, key.to_str().unwrap());
    let daemon = spawn_rhcd(&[
        "run",
        "--config",
        &config,
        "--duration",
        "4",
        "--log-format",
        "json",
    ]);
    std::thread::sleep(Duration::from_millis(300));
    // Three signed states of a robot's first moments, echoing 0: their
    // bytes are those a robot of session 0x4e91a7 sent at the start of any
    // run with this key (made here with the key, as a recorder would have
    // kept them), sent 5 ms apart, then nothing.
    let (di, x, session) = (
        (model_id("double_integrator"), 2),
        [1.0, 0.0, -1.0, 0.0],
        0x4e91a7,
    );
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.connect(("127.0.0.1", port)).unwrap();
    s.set_nonblocking(true).unwrap();
    for n in 1..=3u64 {
        s.send(&state_v3(
            di,
            session,
            n,
            7_000_000_000 + n * 5_000_000,
            &x,
            Some(KEY),
        ))
        .unwrap();
        std::thread::sleep(Duration::from_millis(5));
    }
    // The replayer keeps listening: every input of its session is counted.
    let (start, mut replayed, mut buf) = (clock::now_ns(), 0, [0u8; 256]);
    let mut robot = None;
    while clock::now_ns() < start + 3_000_000_000 {
        while let Ok(len) = s.recv(&mut buf) {
            replayed += u64::from(input_v3(&buf[..len], 2).2 == session);
        }
        if robot.is_none() && clock::now_ns() > start + 1_000_000_000 {
            robot = Some(python_robot(port, "2.5", Some(&key)));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let log = finish(daemon, 20.0);
    let out = robot.unwrap().wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    // The replay opened a session: it was sent inputs, one a 5 ms tick,
    // for at most four times the sample age (0.05 s) after the first: 40.
    let ours = format!("robot session {session:#018x} from 127.0.0.1:");
    let said = |what: &str| {
        let lines = log.lines();
        lines
            .filter(|l| l.contains(&ours) && l.contains(what))
            .count()
    };
    assert_eq!(said(" adopted"), 1, "{log}");
    assert!(
        (1..=41).contains(&replayed),
        "{replayed} inputs to the replay: {log}"
    );
    assert_eq!(said("given up: it never echoed"), 1, "given up once: {log}");
    // The page's robot came later and was adopted, on a free link (no
    // session replaced), and controlled: it exits 0 only with inputs.
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let adopted = log.lines().filter(|l| l.contains(" adopted")).count();
    assert_eq!(adopted, 2, "the replay's session, then the robot's: {log}");
    assert!(!log.contains("was silent for twice"), "{log}");
    let _ = std::fs::remove_dir_all(dir);
}
