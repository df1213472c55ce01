//! The plant link (`docs/protocol.md`): the daemon against robots we did not
//! build into it — `rhcd plant` in another process, and a robot written in
//! this file from the protocol page alone (its bytes are put together here by
//! offset, not by rhcd's encoder) — and against a robot that dies, a daemon
//! that dies, and hostile datagrams.

use crate::alloc_counter;
use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, signal, wait_with_deadline};
use rhcd::config::{Config, raw::Overrides};
use rhcd::link::protocol::{InputDatagram, StateDatagram};
use rhcd::os::clock;
use rhcd::rt::{self, RunOptions};
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A free UDP port on loopback (the daemon binds it a moment later).
fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A scratch directory of this test process.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rhcd-link-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// config/external.toml on `port`, with `from` replaced by `to`, written to `dir`.
fn external_config(dir: &Path, port: u16, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo_file("config/external.toml")).unwrap();
    assert!(text.contains(from), "external.toml has no {from:?}");
    let text = text
        .replace("127.0.0.1:7600", &format!("127.0.0.1:{port}"))
        .replace(from, to);
    let path = dir.join(format!("external-{port}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn spawn(args: &[&str]) -> Child {
    rhcd_command()
        .args(args)
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap()
}

fn daemon(config: &Path, seconds: &str, record: &Path) -> Child {
    let (c, r) = (config.to_str().unwrap(), record.to_str().unwrap());
    let args = ["run", "--config", c, "--duration", seconds, "--record", r];
    spawn(&[&args[..], &["--log-format", "json"]].concat())
}

fn robot(config: &Path, seconds: &str, record: &Path) -> Child {
    let (c, r) = (config.to_str().unwrap(), record.to_str().unwrap());
    spawn(&["plant", "--config", c, "--duration", seconds, "--record", r])
}

/// config/external.toml on a free port in `dir`; its daemon for
/// `daemon_seconds` (recording `daemon.csv`), and once it listens, a robot
/// for `robot_seconds` recording `<robot_record>.csv`.
fn daemon_then_robot(
    dir: &Path,
    daemon_seconds: &str,
    robot_seconds: &str,
    robot_record: &str,
) -> (PathBuf, Child, Child) {
    let config = external_config(dir, free_port(), "", "");
    let d = daemon(&config, daemon_seconds, &dir.join("daemon.csv"));
    std::thread::sleep(std::time::Duration::from_millis(300));
    let r = robot(
        &config,
        robot_seconds,
        &dir.join(format!("{robot_record}.csv")),
    );
    (config, d, r)
}

/// Waits for `child` (at most `seconds`) and returns its stderr.
fn finish(mut child: Child, seconds: f64) -> String {
    assert!(
        wait_with_deadline(&mut child, seconds).is_some(),
        "did not end within {seconds} s"
    );
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    err
}

/// The rows of a CSV record, with its header; an empty cell reads as NaN.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

/// The output point (x + L_a cos θ, y + L_a sin θ) of a unicycle row.
fn output_point(row: &[f64]) -> (f64, f64) {
    let la = 0.25; // config/external.toml's plant.robot.la
    (row[1] + la * row[3].cos(), row[2] + la * row[3].sin())
}

#[test]
fn the_protocol_page_example_decodes_and_inputs_sit_at_the_documented_offsets() {
    let page = std::fs::read_to_string(repo_file("docs/protocol.md")).unwrap();
    let block = page
        .split("```")
        .nth(1)
        .expect("the page has a byte example");
    let bytes: Vec<u8> = block
        .split_whitespace()
        .map(|h| u8::from_str_radix(h, 16).unwrap())
        .collect();
    let s = StateDatagram::<5>::decode(&bytes).unwrap();
    assert_eq!((s.seq, s.stamp_ns, s.rtt_ns), (1, 1000, 0));
    assert_eq!(s.x.as_slice(), &[1.0, 2.0, 0.0, 0.5, -1.0]);

    // An input, laid out by hand from the page's table.
    let mut want = Vec::new();
    want.extend(b"RHCU");
    want.extend(1u16.to_le_bytes());
    want.extend(1u16.to_le_bytes()); // STOP
    want.extend(9u64.to_le_bytes());
    want.extend(7u64.to_le_bytes());
    want.extend(1000u64.to_le_bytes());
    want.extend(20_000_000u64.to_le_bytes());
    want.extend(4.0f64.to_le_bytes());
    want.extend((-1.5f64).to_le_bytes());
    let input = InputDatagram {
        seq: 9,
        answers: 7,
        stamp_ns: 1000,
        timeout_ns: 20_000_000,
        stop: true,
        u: nalgebra::Vector2::new(4.0, -1.5),
    };
    let mut buf = [0u8; 80];
    assert_eq!(input.encode(&mut buf), &want[..]);
}

#[test]
fn over_the_link_the_robot_is_controlled_as_well_as_in_process() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("loopback");
    // The same scenario in one process: [plant.robot] as the plant.
    let inproc = external_config(
        &dir,
        1,
        "[plant]\nkind = \"external\"\n\n[plant.robot]",
        "[plant]",
    );
    let out = finish(daemon(&inproc, "8", &dir.join("inproc.csv")), 20.0);
    let local = final_summary(&out);

    let (_, d, r) = daemon_then_robot(&dir, "8", "10", "robot");
    let out = finish(d, 20.0);
    finish(r, 20.0);
    let link = final_summary(&out);

    let (c_local, c_link) = (
        local["cost"].as_f64().unwrap(),
        link["cost"].as_f64().unwrap(),
    );
    assert!(
        (c_link - c_local).abs() <= 0.05 * c_local,
        "cost over the link {c_link}, in process {c_local}"
    );
    assert_eq!(link["link_losses"], 0, "{link}");
    assert_eq!(link["safety_trips"], 0, "{link}");
    assert_eq!(link["rejected_datagrams"], 0, "{link}");
    assert_eq!(link["non_finite_inputs"], 0, "{link}");
    let misses = link["deadline_misses"].as_u64().unwrap();
    let due = link["intervals_due"].as_u64().unwrap();
    assert!(due >= 15 && misses * 100 <= due, "{misses} misses in {due}");
    // The round trip was measured by the robot and is under two ticks.
    let rtt = link["link_rtt_p50_us"].as_f64().unwrap();
    assert!(rtt > 0.0 && rtt < 2000.0, "{link}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_killed_robot_trips_the_safe_state_and_a_new_one_is_adopted() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("kill-robot");
    let (config, d, first) = daemon_then_robot(&dir, "12", "30", "first");
    std::thread::sleep(std::time::Duration::from_secs(3));
    signal(&first, libc::SIGKILL);
    finish(first, 5.0);
    std::thread::sleep(std::time::Duration::from_secs(2));
    let second = robot(&config, "30", &dir.join("second.csv"));
    let out = finish(d, 25.0);
    signal(&second, libc::SIGTERM);
    finish(second, 5.0);
    let s = final_summary(&out);
    assert_eq!(s["link_losses"], 1, "{s}");
    assert_eq!(s["safety_trips"], 1, "{s}");
    assert_eq!(s["last_trip_cause"], "stale_sample", "{s}");
    assert_eq!(s["non_finite_inputs"], 0, "{s}");

    // The daemon's record: the robot's state stops changing at its death;
    // the applied input is zero (STOP) from the trip on.
    let (_, rows) = csv(&dir.join("daemon.csv"));
    let dt = 0.001;
    // From 1 s on (the robot was killed at about 3 s): the first tick whose
    // state is the previous tick's and still the same 50 ticks later.
    let frozen_from = (1..rows.len() - 50)
        .find(|&i| {
            rows[i][0] > 1.0
                && rows[i][1..6] == rows[i - 1][1..6]
                && rows[i][1..6] == rows[i + 50][1..6]
        })
        .expect("the state froze");
    let last_new = rows[frozen_from - 1][0];
    let trip = rows[frozen_from..]
        .iter()
        .find(|r| r[6] == 0.0 && r[7] == 0.0)
        .expect("zero input after the loss")[0];
    // max_sample_age = 0.01 s: the trip comes on the 11th tick without a state.
    assert!(
        trip - last_new <= 0.011 + 1e-9 + dt,
        "last state at {last_new}, trip at {trip}"
    );
    assert!(rows.iter().all(|r| r[6].is_finite() && r[7].is_finite()));

    // The second robot: STOP first, then control again, and it tracks the
    // set point of [8, 12) s, (0, 2), by the end.
    let (header, rows) = csv(&dir.join("second.csv"));
    let stop = column(&header, "stop");
    assert!(
        rows.iter().take(20).any(|r| r[stop] == 1.0),
        "STOP sent to the new robot"
    );
    let resumed = rows.iter().position(|r| r[stop] == 0.0 && r[6] != 0.0);
    assert!(resumed.is_some(), "control resumed");
    let (_, rows) = csv(&dir.join("daemon.csv"));
    let (px, py) = output_point(rows.last().unwrap());
    let err = (px.powi(2) + (py - 2.0).powi(2)).sqrt();
    assert!(err < 0.3, "output point at ({px}, {py}) at the end");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_killed_daemon_leaves_the_robot_with_zero_inputs_within_its_timeout() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("kill-daemon");
    let (_, d, r) = daemon_then_robot(&dir, "30", "5", "robot");
    std::thread::sleep(std::time::Duration::from_secs(3));
    signal(&d, libc::SIGKILL);
    finish(d, 5.0);
    finish(r, 10.0);
    let (header, rows) = csv(&dir.join("robot.csv"));
    let (f, tau, age) = (
        column(&header, "F"),
        column(&header, "tau"),
        column(&header, "input_age"),
    );
    // The last row at which an input had just arrived (age under a tick).
    let last = rows
        .iter()
        .rposition(|r| r[age] < 0.001)
        .expect("inputs arrived");
    assert!(
        rows[last][f] != 0.0 || rows[last][tau] != 0.0,
        "it was being driven"
    );
    let zero = rows[last..]
        .iter()
        .find(|r| r[f] == 0.0 && r[tau] == 0.0)
        .expect("zeroed after the daemon died");
    let timeout = 0.02; // config/external.toml's link.timeout
    assert!(
        zero[0] - rows[last][0] <= timeout + 0.002 + 1e-9,
        "last input at {}, zero at {}",
        rows[last][0],
        zero[0]
    );
    // And zero from then on.
    let z = rows.iter().position(|r| std::ptr::eq(r, zero)).unwrap();
    assert!(rows[z..].iter().all(|r| r[f] == 0.0 && r[tau] == 0.0));
    let _ = std::fs::remove_dir_all(dir);
}

/// A state datagram laid out by hand from the protocol page.
fn state_bytes(seq: u64, stamp: u64, x: [f64; 5]) -> Vec<u8> {
    let mut b = Vec::with_capacity(72);
    b.extend(b"RHCS");
    b.extend(1u16.to_le_bytes());
    b.extend(0u16.to_le_bytes());
    b.extend(seq.to_le_bytes());
    b.extend(stamp.to_le_bytes());
    b.extend(0u64.to_le_bytes());
    for v in x {
        b.extend(v.to_le_bytes());
    }
    b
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
    let mut buf = [0u8; 128];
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
            let mut version = state_bytes(10 * n + 3, now, marked);
            version[4] = 2;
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
            let d = InputDatagram::<2>::decode(&buf[..len]).expect("the daemon's inputs are valid");
            answers.push(d.answers);
        }
    }
    (answers, bad, stale)
}

#[test]
fn hostile_datagrams_are_counted_never_applied_and_the_fast_thread_never_allocates() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let port = free_port();
    let text = std::fs::read_to_string(repo_file("config/external.toml"))
        .unwrap()
        .replace("127.0.0.1:7600", &format!("127.0.0.1:{port}"))
        // Hold the robot where it is: one waypoint at its position.
        .replace(
            "waypoints = [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]]",
            "waypoints = [[0.75, 0.0]]",
        );
    let cfg = Config::parse(&text, "external+", &Overrides::default()).unwrap();
    let dir = scratch("hostile");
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
