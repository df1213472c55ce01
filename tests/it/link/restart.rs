//! `rhcd plant` as a robot should be: it follows a restarted daemon (a new
//! session, numbering from 1 again), and it trusts no daemon beyond its own
//! config: a timeout longer than its own `link.timeout` is cut to it, and an
//! input outside the model's bounds or not finite is refused.

use super::{column, csv, daemon, external_config, finish, free_port, robot, scratch};
use crate::daemon::RT_LOCK;
use crate::run_assert::{assert_run, last_summary};
use rhcd::link::protocol::{InputDatagram, Wire};
use rhcd::os::clock;
use std::net::UdpSocket;

#[test]
fn rhcd_plant_follows_a_restarted_daemon() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("restart");
    let config = external_config(&dir, free_port(), "", "");
    let first = daemon(&config, "2", &dir.join("first.csv"));
    std::thread::sleep(std::time::Duration::from_millis(300));
    let r = {
        let c = config.to_str().unwrap();
        let rec = dir.join("robot.csv");
        crate::common::spawn_rhcd(&[
            "plant",
            "--config",
            c,
            "--duration",
            "6",
            "--record",
            rec.to_str().unwrap(),
            "--log-format",
            "json",
        ])
    };
    finish(first, 20.0);
    std::thread::sleep(std::time::Duration::from_millis(300));
    let second = daemon(&config, "2", &dir.join("second.csv"));
    let out = finish(second, 20.0);
    let robot_log = finish(r, 20.0);
    // The second daemon controlled the robot it found. (Not its verdict:
    // beside stress-ng a 2 s run may miss 1 % of its periods to the host,
    // "degraded", which says nothing about following a restart.)
    for held in ["\"safety_trips\":0,", "\"link_losses\":0,"] {
        assert_run!(last_summary(&out), out.contains(held), "{held} missing");
    }
    assert!(robot_log.contains("\"daemon_sessions\":2"), "{robot_log}");
    // Driven, then zero while no daemon ran, then driven again.
    let (header, rows) = csv(&dir.join("robot.csv"));
    let (f, age) = (column(&header, "F"), column(&header, "input_age"));
    let driven = |r: &Vec<f64>| r[f] != 0.0 && r[age] < 0.002;
    let end_first = rows
        .iter()
        .position(driven)
        .and_then(|i| rows[i..].iter().position(|r| !driven(r)).map(|j| i + j));
    let end_first = end_first.expect("driven by the first daemon");
    let idle = rows[end_first..].iter().position(|r| r[f] == 0.0).unwrap() + end_first;
    let gap = rows[idle..].iter().take_while(|r| !driven(r)).count();
    assert!(gap > 200, "no daemon for {gap} ticks");
    let again = rows[idle + gap..].iter().filter(|r| driven(r)).count();
    assert!(
        again > 1000,
        "driven by the second daemon for {again} ticks"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn rhcd_plant_caps_the_daemons_timeout_and_refuses_inputs_beyond_the_bounds() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("distrust");
    let port = free_port();
    let config = external_config(
        &dir,
        port,
        "max_consecutive_misses = 3",
        "max_consecutive_misses = 3\ninput_min = [-4.0, -1.0]\ninput_max = [4.0, 1.0]",
    );
    // A daemon of our own, written against the library's codec: it answers
    // the robot's session with F = 3 N and a timeout of 2⁶⁴ − 1 ns for
    // 0.3 s, then sends inputs beyond the bounds and non-finite ones.
    let socket = UdpSocket::bind(("127.0.0.1", port)).unwrap();
    let r = robot(&config, "1.5", &dir.join("robot.csv"));
    let wire = Wire::new("unicycle", 5, 2, None);
    let mut buf = [0u8; 512];
    let (len, from) = socket.recv_from(&mut buf).unwrap();
    let robot_session = wire.decode_state::<5>(&buf[..len]).unwrap().session;
    let start = clock::now_ns();
    for n in 1..=600u64 {
        clock::sleep_until(start + n * 1_000_000, 0);
        let u = match n {
            ..=300 => [3.0, 0.5],
            301..=450 => [50.0, 0.0],
            _ => [f64::MAX, 0.0],
        };
        let input = InputDatagram {
            daemon_session: 0xdae,
            robot_session,
            seq: n,
            answers: 0,
            // A state measured now on the robot's clock (this host's
            // monotonic clock): the page's robots refuse a late one.
            stamp_ns: clock::now_ns(),
            timeout_ns: u64::MAX,
            stop: false,
            u: u.into(),
        };
        socket
            .send_to(wire.encode_input(&input, &mut buf), from)
            .unwrap();
    }
    let log = finish(r, 10.0);
    let refused: u64 = log
        .split("rejected_datagrams=")
        .nth(1)
        .and_then(|s| s.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|s| s.parse().ok())
        .expect("the robot's summary");
    assert!(refused >= 290, "{refused} refused: {log}");
    let (header, rows) = csv(&dir.join("robot.csv"));
    let (f, age) = (column(&header, "F"), column(&header, "input_age"));
    assert!(
        rows.iter().all(|r| r[f] == 0.0 || r[f] == 3.0),
        "only F = 3 N was applied"
    );
    let last = rows.iter().rposition(|r| r[f] == 3.0).expect("driven");
    assert!(rows[last][age] <= 0.020 + 1e-9);
    assert!(rows[last + 1..].iter().all(|r| r[f] == 0.0));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn rhcd_plant_without_bounds_refuses_an_absurd_input_and_never_sends_a_non_finite_state() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("absurd");
    let port = free_port();
    // config/external.toml sets no input bounds: only magnitude guards.
    let config = external_config(&dir, port, "", "");
    let socket = UdpSocket::bind(("127.0.0.1", port)).unwrap();
    let r = robot(&config, "1.0", &dir.join("robot.csv"));
    let wire = Wire::new("unicycle", 5, 2, None);
    let mut buf = [0u8; 512];
    let (len, from) = socket.recv_from(&mut buf).unwrap();
    let robot_session = wire.decode_state::<5>(&buf[..len]).unwrap().session;
    let start = clock::now_ns();
    socket.set_nonblocking(true).unwrap();
    let mut states = 0;
    for n in 1..=600u64 {
        clock::sleep_until(start + n * 1_000_000, 0);
        // F = 1e308 N, then 2 N.
        let u = if n <= 300 { [1e308, 0.0] } else { [2.0, 0.0] };
        let input = InputDatagram {
            daemon_session: 0xdae,
            robot_session,
            seq: n,
            answers: 0,
            // A state measured now on the robot's clock (this host's
            // monotonic clock): the page's robots refuse a late one.
            stamp_ns: clock::now_ns(),
            timeout_ns: 20_000_000,
            stop: false,
            u: u.into(),
        };
        socket
            .send_to(wire.encode_input(&input, &mut buf), from)
            .unwrap();
        // Every state it sent decodes: finite, the daemon would take it.
        while let Ok(len) = socket.recv(&mut buf) {
            wire.decode_state::<5>(&buf[..len]).expect("a valid state");
            states += 1;
        }
    }
    let log = finish(r, 10.0);
    assert!(states > 500, "{states} states");
    let said = "an input refused: an input of magnitude above 1e6";
    assert_eq!(log.matches(said).count(), 1, "{log}");
    let (header, rows) = csv(&dir.join("robot.csv"));
    let f = column(&header, "F");
    assert!(
        rows.iter().all(|r| r[f] == 0.0 || r[f] == 2.0),
        "only F = 2 N"
    );
    assert!(rows.iter().any(|r| r[f] == 2.0), "F = 2 N was applied");
    // The state's columns (x, y, θ, v, ω) finite in every row.
    assert!(rows.iter().all(|r| r[1..6].iter().all(|v| v.is_finite())));
    assert!(log.contains("nonfinite_states=0"), "{log}");
    let _ = std::fs::remove_dir_all(dir);
}
