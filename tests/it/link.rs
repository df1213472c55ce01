//! The plant link (`docs/protocol.md`): the daemon against robots we did not
//! build into it — `rhcd plant` in another process, and a robot written
//! from the protocol page alone ([`hostile`]: its bytes are put together by
//! offset, not by rhcd's encoder) — and against a robot that dies, a daemon
//! that dies ([`losses`]), and hostile datagrams. The helpers here run both
//! ends as processes and read their records.

mod far_start;
mod hostile;
mod key_file;
mod late_inputs;
mod losses;
mod minimal;
mod rate;
mod redraw;
mod refusals;
mod replay_start;
mod restart;
mod runs;
mod seq_leap;
mod sessions;
mod stall;
mod stamps;

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, wait_with_deadline};
use rhcd::link::protocol::{InputDatagram, Wire, model_id};
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::Child;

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

fn daemon(config: &Path, seconds: &str, record: &Path) -> Child {
    let (c, r) = (config.to_str().unwrap(), record.to_str().unwrap());
    let args = ["run", "--config", c, "--duration", seconds, "--record", r];
    spawn_rhcd(&[&args[..], &["--log-format", "json"]].concat())
}

fn robot(config: &Path, seconds: &str, record: &Path) -> Child {
    let (c, r) = (config.to_str().unwrap(), record.to_str().unwrap());
    spawn_rhcd(&["plant", "--config", c, "--duration", seconds, "--record", r])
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

/// The unicycle's model id, from the page's table.
const UNICYCLE: u64 = 0xf4da93fac322a74d;

/// A version-3 state datagram laid out by hand from the protocol page: the
/// header of model `model` (n = x.len(), m), then session, the daemon run
/// it follows (0: none yet), seq, stamp, rtt and x, signed with `key` when
/// given.
fn state_in_run(
    (model, m): (u64, u16),
    session: u64,
    run: u64,
    seq: u64,
    stamp: u64,
    x: &[f64],
    key: Option<&[u8]>,
) -> Vec<u8> {
    let mut b = Vec::with_capacity(128);
    b.extend(b"RHCS");
    b.extend(3u16.to_le_bytes());
    b.extend(if key.is_some() { 2u16 } else { 0 }.to_le_bytes());
    b.extend((x.len() as u16).to_le_bytes());
    b.extend(m.to_le_bytes());
    b.extend(0u32.to_le_bytes());
    b.extend(model.to_le_bytes());
    for v in [session, run, seq, stamp, 0] {
        b.extend(v.to_le_bytes());
    }
    for v in x {
        b.extend(v.to_le_bytes());
    }
    if let Some(k) = key {
        let tag = rhcd::link::mac::Mac::from_key(k).tag(&b);
        b.extend(tag);
    }
    b
}

/// [`state_in_run`] of a robot that has followed no daemon run yet.
fn state_v3(
    model: (u64, u16),
    session: u64,
    seq: u64,
    stamp: u64,
    x: &[f64],
    key: Option<&[u8]>,
) -> Vec<u8> {
    state_in_run(model, session, 0, seq, stamp, x, key)
}

/// The fields of a version-3 input read by offset from the page: (flags,
/// daemon_session, robot_session, seq, answers, u).
fn input_v3(b: &[u8], m: usize) -> (u16, u64, u64, u64, u64, Vec<f64>) {
    let u64_at = |at: usize| u64::from_le_bytes(b[at..at + 8].try_into().unwrap());
    assert_eq!(&b[0..4], b"RHCU");
    assert_eq!(u16::from_le_bytes([b[4], b[5]]), 3);
    let u = (0..m).map(|i| f64::from_bits(u64_at(72 + 8 * i))).collect();
    let flags = u16::from_le_bytes([b[6], b[7]]);
    (flags, u64_at(24), u64_at(32), u64_at(40), u64_at(48), u)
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
    assert_eq!(model_id("unicycle"), UNICYCLE, "the page's model id");
    let wire = Wire::new("unicycle", 5, 2, None);
    let s = wire.decode_state::<5>(&bytes).unwrap();
    assert_eq!(
        (s.session, s.daemon_session, s.seq, s.stamp_ns, s.rtt_ns),
        (0x0123456789abcdef, 0xd1, 1, 1000, 0)
    );
    assert_eq!(s.x.as_slice(), &[1.0, 2.0, 0.0, 0.5, -1.0]);
    let by_hand = state_in_run(
        (UNICYCLE, 2),
        0x0123456789abcdef,
        0xd1,
        1,
        1000,
        &[1.0, 2.0, 0.0, 0.5, -1.0],
        None,
    );
    assert_eq!(by_hand, bytes);
    // Every model id of the page's table.
    for (kind, id) in [
        ("double_integrator", 0xff7dc44756b6a3d4),
        ("cartpole", 0x4de7f6e6349f59c1),
        ("kinematic_unicycle", 0x7e3e1345990d024f),
    ] {
        assert!(page.contains(&format!("`{id:#018x}`")), "{kind}");
        assert_eq!(model_id(kind), id, "{kind}");
    }

    // An input, laid out by hand from the page's table: a STOP carries
    // zeros, whatever the daemon held.
    let mut want = Vec::new();
    want.extend(b"RHCU");
    want.extend(3u16.to_le_bytes());
    want.extend(1u16.to_le_bytes()); // STOP
    want.extend(5u16.to_le_bytes());
    want.extend(2u16.to_le_bytes());
    want.extend(0u32.to_le_bytes());
    want.extend(UNICYCLE.to_le_bytes());
    for v in [0xd1u64, 0x0123456789abcdef, 9, 7, 1000, 20_000_000] {
        want.extend(v.to_le_bytes());
    }
    want.extend(0.0f64.to_le_bytes());
    want.extend(0.0f64.to_le_bytes());
    let input = InputDatagram {
        daemon_session: 0xd1,
        robot_session: 0x0123456789abcdef,
        seq: 9,
        answers: 7,
        stamp_ns: 1000,
        timeout_ns: 20_000_000,
        stop: true,
        u: nalgebra::Vector2::new(4.0, -1.5),
    };
    let mut buf = [0u8; 256];
    assert_eq!(wire.encode_input(&input, &mut buf), &want[..]);
    let (flags, .., u) = input_v3(&want, 2);
    assert_eq!((flags, u), (1, vec![0.0, 0.0]));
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
    // 5 s each, ten intervals of h = 0.5 s.
    let out = finish(daemon(&inproc, "5", &dir.join("inproc.csv")), 20.0);
    let local = final_summary(&out);

    let (_, d, r) = daemon_then_robot(&dir, "5", "6", "robot");
    let out = finish(d, 20.0);
    finish(r, 20.0);
    let link = final_summary(&out);

    let (c_local, c_link) = (
        local["cost"].as_f64().unwrap(),
        link["cost"].as_f64().unwrap(),
    );
    // On a failure, what each run went through (a host stall, a stale
    // state, a slow round trip) is in the message.
    let seen = |s: &serde_json::Value| {
        [
            "missed_periods",
            "stale_samples",
            "deadline_misses",
            "link_rtt_p99_us",
        ]
        .map(|k| format!("{k} {}", s[k]))
        .join(", ")
    };
    assert!(
        (c_link - c_local).abs() <= 0.05 * c_local,
        "cost over the link {c_link} ({}), in process {c_local} ({})",
        seen(&link),
        seen(&local)
    );
    assert_eq!(link["link_losses"], 0, "{link}");
    assert_eq!(link["safety_trips"], 0, "{link}");
    assert_eq!(link["rejected_datagrams"], 0, "{link}");
    assert_eq!(link["non_finite_inputs"], 0, "{link}");
    let misses = link["deadline_misses"].as_u64().unwrap();
    let due = link["intervals_due"].as_u64().unwrap();
    assert!(due >= 9 && misses * 100 <= due, "{misses} misses in {due}");
    // The round trip was measured by the robot and is under two ticks.
    let rtt = link["link_rtt_p50_us"].as_f64().unwrap();
    assert!(rtt > 0.0 && rtt < 2000.0, "{link}");
    let _ = std::fs::remove_dir_all(dir);
}

/// A named model over the link: the datagrams carry the cart-pole's four
/// states and one force (64 and 48 bytes), and `rhcd plant` as the robot
/// swings up and holds as in process.
#[test]
fn the_cart_pole_swings_up_over_the_link() {
    let _lock = RT_LOCK.lock();
    let dir = scratch("cartpole");
    let port = free_port();
    let text = std::fs::read_to_string(repo_file("config/cartpole.toml"))
        .unwrap()
        .replacen(
            "[plant]\n",
            "[plant]\nkind = \"external\"\n[plant.robot]\n",
            1,
        )
        .replace(
            "[simulation]",
            &format!("[link]\nlisten = \"127.0.0.1:{port}\"\n[simulation]"),
        );
    let kinds: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("kind = \""))
        .collect();
    assert_eq!(kinds[1], "kind = \"external\"", "{kinds:?}");
    let config = dir.join("cartpole-external.toml");
    std::fs::write(&config, &text).unwrap();
    let d = daemon(&config, "3", &dir.join("daemon.csv"));
    std::thread::sleep(std::time::Duration::from_millis(300));
    let r = robot(&config, "3.5", &dir.join("robot.csv"));
    let daemon_log = finish(d, 20.0);
    finish(r, 20.0);
    // Healthy, or degraded by a plan late under a loaded machine's tests
    // (its first plan is due 20 ms after the first state): never failed.
    assert!(daemon_log.contains("\"kind\":\"final\""), "{daemon_log}");
    assert!(
        !daemon_log.contains("\"verdict\":\"failed\""),
        "{daemon_log}"
    );
    let (header, rows) = csv(&dir.join("robot.csv"));
    assert_eq!(header[..6], ["t", "p", "theta", "v", "omega", "F"]);
    let theta = column(&header, "theta");
    // The robot started hanging (θ = π); 2 s after the daemon's first
    // input it is upright and stays there.
    assert!((rows[0][theta] - std::f64::consts::PI).abs() < 1e-12);
    let upright = rows[2300..2900]
        .iter()
        .map(|r| r[theta].abs())
        .fold(0.0, f64::max);
    assert!(upright < 0.05, "max |theta| from 2.3 s to 2.9 s: {upright}");
    let _ = std::fs::remove_dir_all(&dir);
}
