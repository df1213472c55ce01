//! A signed link binds its datagrams to one daemon run (docs/protocol.md,
//! Sessions): signed states recorded in one run and replayed to the next are
//! refused and the page's robot is controlled; inputs of another run are
//! refused by `rhcd plant`, which follows a new run only with a new session.

use super::minimal::{double_integrator_config, python_robot};
use super::{
    column, csv, external_config, finish, free_port, input_v3, robot, scratch, state_in_run,
};
use crate::common::spawn_rhcd;
use crate::daemon::RT_LOCK;
use crate::lifecycle::final_summary;
use rhcd::link::mac::Mac;
use rhcd::link::protocol::{InputDatagram, StateDatagram, Wire, model_id};
use rhcd::os::clock;
use std::net::UdpSocket;

const KEY: &[u8] = b"a key of thirty-two bytes, kept.";

/// The number after `name=` in `rhcd plant`'s summary line.
pub(super) fn counted(log: &str, name: &str) -> u64 {
    log.split(&format!("{name}="))
        .nth(1)
        .and_then(|s| s.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no {name} in the robot's summary: {log}"))
}

#[test]
fn signed_states_recorded_in_one_run_are_refused_by_the_next_and_the_robot_is_controlled() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("runs-replay");
    let key_file = dir.join("link.key");
    std::fs::write(&key_file, KEY).unwrap();
    super::key_file::owner_only(&key_file);
    let port = free_port();
    let config = double_integrator_config(&dir, port, key_file.to_str().unwrap());
    let run = |seconds: &str| {
        let args = ["run", "--config", &config, "--duration", seconds];
        spawn_rhcd(&[&args[..], &["--log-format", "json"]].concat())
    };
    // Run 1: a robot of our own, laid out from the page, echoing the run of
    // its inputs. Its signed states are kept once they echo it, as a process
    // on the path would record them.
    let first = run("1.5");
    std::thread::sleep(std::time::Duration::from_millis(300));
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.connect(("127.0.0.1", port)).unwrap();
    s.set_nonblocking(true).unwrap();
    let (di, x, session) = (
        (model_id("double_integrator"), 2),
        [1.0, 0.0, -1.0, 0.0],
        0x5ec0de,
    );
    let (start, mut run1, mut recorded, mut buf) = (clock::now_ns(), 0, Vec::new(), [0u8; 256]);
    for n in 1..=400u64 {
        clock::sleep_until(start + n * 5_000_000, 0);
        let d = state_in_run(di, session, run1, n, clock::now_ns(), &x, Some(KEY));
        let _ = s.send(&d);
        if run1 != 0 {
            recorded.push(d);
        }
        while let Ok(len) = s.recv(&mut buf) {
            run1 = input_v3(&buf[..len], 2).1;
        }
    }
    let log1 = finish(first, 20.0);
    let ours = format!("robot session {session:#018x} from");
    assert!(log1.contains(&ours), "run 1 controlled our robot: {log1}");
    assert!(recorded.len() > 200, "{} states echo run 1", recorded.len());

    // Run 2, the same key: the recording is replayed from another port, one
    // state per 5 ms, starting before the page's robot does.
    let second = run("4");
    std::thread::sleep(std::time::Duration::from_millis(300));
    let replayer = std::thread::spawn(move || {
        let s = UdpSocket::bind("127.0.0.1:0").unwrap();
        s.connect(("127.0.0.1", port)).unwrap();
        let start = clock::now_ns();
        for (i, d) in recorded.iter().enumerate() {
            clock::sleep_until(start + i as u64 * 5_000_000, 0);
            s.send(d).unwrap();
        }
        recorded.len() as u64
    });
    std::thread::sleep(std::time::Duration::from_millis(100));
    let robot = python_robot(port, "5", Some(&key_file));
    let log = finish(second, 20.0);
    let replayed = replayer.join().unwrap();
    let out = robot.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let sum = final_summary(&log);
    // Every replayed state refused; none of the robot's.
    assert_eq!(sum["rejected_datagrams"], replayed, "{sum}");
    assert_eq!(sum["link_losses"], 0, "{sum}");
    assert_eq!(sum["safety_trips"], 0, "{sum}");
    assert!(!log.contains(&ours), "the replay was adopted: {log}");
    let said = format!("names daemon run {run1:#018x}, not this one");
    assert_eq!(log.matches(&said).count(), 1, "{said:?} once: {log}");
    let last: Vec<f64> = String::from_utf8(out.stdout)
        .unwrap()
        .trim()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let dist = last[0].hypot(last[2]);
    assert!(
        dist < 0.5,
        "the robot ended at {last:?}, {dist} m from the set point"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn rhcd_plant_refuses_inputs_of_another_daemon_run_and_follows_a_new_run_only_with_a_new_session() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("runs-robot");
    let key_file = dir.join("link.key");
    std::fs::write(&key_file, KEY).unwrap();
    super::key_file::owner_only(&key_file);
    let port = free_port();
    let unsigned = "# key_file = \"/etc/rhcd/link.key\"";
    let signed = format!("key_file = \"{}\"  #", key_file.display());
    let config = external_config(&dir, port, unsigned, &signed);
    // Daemon runs of our own, written against the library's codec.
    let socket = UdpSocket::bind(("127.0.0.1", port)).unwrap();
    let r = robot(&config, "3", &dir.join("robot.csv"));
    let wire = Wire::new("unicycle", 5, 2, Some(Mac::from_key(KEY)));
    let mut buf = [0u8; 512];
    let (len, from) = socket.recv_from(&mut buf).unwrap();
    let first = wire.decode_state::<5>(&buf[..len]).unwrap();
    assert_eq!(first.daemon_session, 0, "no run followed yet");
    socket.set_nonblocking(true).unwrap();
    let newest = |socket: &UdpSocket, buf: &mut [u8; 512]| {
        let mut last: Option<StateDatagram<5>> = None;
        while let Ok(len) = socket.recv(buf) {
            last = Some(wire.decode_state::<5>(&buf[..len]).unwrap());
        }
        last
    };
    let (run_a, run_b) = (0xa1, 0xb2);
    let input = |run, robot_session, seq, f: f64| {
        let i = InputDatagram {
            daemon_session: run,
            robot_session,
            seq,
            answers: 0,
            // A state measured now on the robot's clock (this host's
            // monotonic clock): the page's robots refuse a late one.
            stamp_ns: clock::now_ns(),
            timeout_ns: 20_000_000,
            stop: false,
            u: [f, 0.0].into(),
        };
        wire.encode_input(&i, &mut [0u8; 512]).to_vec()
    };
    // Run A: 0.3 s of F = 2 N, each input kept as one on the path would.
    let start = clock::now_ns();
    let mut recorded = Vec::new();
    let mut echoed = None;
    for n in 1..=300u64 {
        clock::sleep_until(start + n * 1_000_000, 0);
        let d = input(run_a, first.session, n, 2.0);
        socket.send_to(&d, from).unwrap();
        recorded.push(d);
        echoed = newest(&socket, &mut buf).or(echoed);
    }
    let echoed = echoed.expect("states during run A");
    assert_eq!(
        (echoed.session, echoed.daemon_session),
        (first.session, run_a)
    );
    // Run B to the same session for 0.5 s, well past the robot's 20 ms
    // timeout: F = -2 N is never applied.
    for n in 1..=500u64 {
        clock::sleep_until(start + (300 + n) * 1_000_000, 0);
        socket
            .send_to(&input(run_b, first.session, n, -2.0), from)
            .unwrap();
        let _ = newest(&socket, &mut buf);
    }
    // A second after run A's last input the robot draws a new session,
    // which follows no run yet.
    let until = clock::now_ns() + 2_000_000_000;
    let fresh = loop {
        assert!(clock::now_ns() < until, "no new session within 2 s");
        match newest(&socket, &mut buf) {
            Some(s) if s.session != first.session => break s,
            _ => clock::sleep_until(clock::now_ns() + 1_000_000, 0),
        }
    };
    assert_eq!(fresh.daemon_session, 0);
    // Run B controls the new session (F = -1 N) while run A's inputs are
    // replayed: those are never applied.
    let start = clock::now_ns();
    for (n, old) in (501..=800u64).zip(&recorded) {
        clock::sleep_until(start + (n - 500) * 1_000_000, 0);
        socket
            .send_to(&input(run_b, fresh.session, n, -1.0), from)
            .unwrap();
        socket.send_to(old, from).unwrap();
    }
    let log = finish(r, 10.0);
    assert_eq!(counted(&log, "rejected_datagrams"), 500 + 300, "{log}");
    assert_eq!(counted(&log, "daemon_sessions"), 2, "{log}");
    // Run B is followed only by the session drawn after run A's last input
    // (another is drawn a second after run B stops).
    assert!(counted(&log, "robot_sessions") >= 1, "{log}");
    let drawn = log.find("no input for 1 s: robot session").expect(&log);
    let followed = log.find("daemon session 0x00000000000000b2 followed");
    assert!(followed.is_some_and(|at| at > drawn), "{log}");
    assert!(
        log.contains("from daemon run 0x00000000000000b2, not 0x00000000000000a1"),
        "{log}"
    );
    let (header, rows) = csv(&dir.join("robot.csv"));
    let f = column(&header, "F");
    assert!(
        rows.iter().all(|r| [0.0, 2.0, -1.0].contains(&r[f])),
        "only run A's F = 2 N and the new session's F = -1 N applied"
    );
    let by = |v: f64| rows.iter().filter(|r| r[f] == v).count();
    assert!(by(2.0) > 250 && by(-1.0) > 250, "{} {}", by(2.0), by(-1.0));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_pages_robot_never_applies_an_input_of_another_run_than_its_sessions() {
    let dir = scratch("runs-python");
    let key_file = dir.join("link.key");
    std::fs::write(&key_file, KEY).unwrap();
    super::key_file::owner_only(&key_file);
    let port = free_port();
    // Daemon runs of our own, written against the library's codec.
    let socket = UdpSocket::bind(("127.0.0.1", port)).unwrap();
    let robot = python_robot(port, "1.5", Some(&key_file));
    let wire = Wire::new("double_integrator", 4, 2, Some(Mac::from_key(KEY)));
    let mut buf = [0u8; 512];
    let (len, from) = socket.recv_from(&mut buf).unwrap();
    let first = wire.decode_state::<4>(&buf[..len]).unwrap();
    let input = |run, seq, u: [f64; 2]| {
        let i = InputDatagram {
            daemon_session: run,
            robot_session: first.session,
            seq,
            answers: 0,
            // A state measured now on the robot's clock (this host's
            // monotonic clock): the page's robots refuse a late one.
            stamp_ns: clock::now_ns(),
            timeout_ns: 20_000_000,
            stop: false,
            u: u.into(),
        };
        wire.encode_input(&i, &mut [0u8; 512]).to_vec()
    };
    // Run A holds the robot still for 0.3 s; then run B, to the same
    // session, pushes at 1 m/s² for 0.5 s: had the robot followed it, it
    // would have moved by 0.125 m.
    let start = clock::now_ns();
    for n in 1..=160u64 {
        clock::sleep_until(start + n * 5_000_000, 0);
        let (run, seq, u) = match n {
            ..=60 => (0xa1, n, [0.0, 0.0]),
            _ => (0xb2, n - 60, [1.0, 0.0]),
        };
        socket.send_to(&input(run, seq, u), from).unwrap();
    }
    let out = robot.wait_with_output().unwrap();
    // It ends where it started, unmoved; it got inputs (of run A), so it
    // exits 0.
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        "1.000000,0.000000,-1.000000,0.000000"
    );
    // Its states echo run A once it has taken an input of it.
    let mut echoes = std::collections::BTreeSet::new();
    socket.set_nonblocking(true).unwrap();
    while let Ok(len) = socket.recv(&mut buf) {
        echoes.insert(wire.decode_state::<4>(&buf[..len]).unwrap().daemon_session);
    }
    assert!(
        echoes.contains(&0xa1) && !echoes.contains(&0xb2),
        "{echoes:?}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
