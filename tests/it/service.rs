//! `rhcd run` as a service: commands on the control socket, driven by a
//! client written here from docs/protocol.md's "Control socket" section; and
//! what the service tests share (their config, the daemon's command, the
//! client, the record). The socket's path and `rhcd ctl` are `ctl`'s tests,
//! reloads `reload`'s.

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, wait_with_deadline};
use crate::run_assert::assert_run;
use serde_json::Value;
use std::io::{BufRead, BufReader, Write};
use std::os::unix::fs::PermissionsExt;
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

/// Tick and sampling period of [`config_text`].
const TICK: f64 = 0.001;
pub(crate) const H: f64 = 0.5;
/// How far `stats`'s time may lag the fast loop, s: the reporter drains
/// its records every 5 ms.
pub(crate) const STATS_LAG: f64 = 0.02;

/// soak.toml's robot and controller without its gusts, one set point at
/// (0.5, 0), a summary every second and a control socket at `socket`.
pub(crate) fn config_text(socket: &Path, horizon: f64, waypoint: [f64; 2]) -> String {
    format!(
        r#"[plant]
kind = "unicycle"
initial_state = [0.0, 0.0, 0.0, 0.0]
mass = 4.0
inertia = 0.08
la = 0.25
theta0 = 0.0

[reference]
waypoints = [[{}, {}]]
dwell = 100.0

[ocp]
horizon = {horizon}
step = 0.05
q = [1.0, 1.0, 1.0, 1.0]
r = [1.0, 1.0]

[ocp.terminal]
kind = "chen_allgower"
kappa = 0.1

[control]
strategy = "modified"
sampling_period = {H}
tick = {TICK}

[realtime]
fast_core = 1
plant_core = 1
optimizer_core = 0
fast_priority = 80
plant_priority = 70

[report]
summary_interval = 1.0

[service]
control_socket = "{}"
"#,
        waypoint[0],
        waypoint[1],
        socket.display()
    )
}

/// A fresh directory for one test.
fn test_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rhcd-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `rhcd run` on `config` for `seconds`, JSON logs on a pipe.
pub(crate) fn daemon(config: &Path, seconds: f64, record: Option<&Path>) -> std::process::Command {
    let mut cmd = rhcd_command();
    cmd.args([
        "run",
        "--config",
        config.to_str().unwrap(),
        "--log-format",
        "json",
    ])
    .args(["--duration", &seconds.to_string()]);
    if let Some(r) = record {
        cmd.args(["--record", r.to_str().unwrap()]);
    }
    cmd.stderr(Stdio::piped()).stdout(Stdio::null());
    cmd
}

pub(crate) fn spawn(config: &Path, seconds: f64, record: Option<&Path>) -> Child {
    daemon(config, seconds, record).spawn().unwrap()
}

/// A test's directory, its socket path and its config (set point (0.5, 0)).
pub(crate) fn setup(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let dir = test_dir(name);
    let (socket, config) = (dir.join("ctl.sock"), dir.join("c.toml"));
    std::fs::write(&config, config_text(&socket, 5.0, [0.5, 0.0])).unwrap();
    (dir, socket, config)
}

pub(crate) fn stderr_of(child: &mut Child) -> String {
    let mut s = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut s).unwrap();
    s
}

/// The protocol page's client: one JSON object per line, one reply per line.
pub(crate) struct Client {
    out: UnixStream,
    replies: BufReader<UnixStream>,
}

impl Client {
    /// Connects once the daemon has made its socket (within 5 s).
    pub(crate) fn connect(path: &Path) -> Self {
        let start = Instant::now();
        loop {
            if let Ok(s) = UnixStream::connect(path) {
                s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
                return Self {
                    replies: BufReader::new(s.try_clone().unwrap()),
                    out: s,
                };
            }
            assert!(
                start.elapsed() < Duration::from_secs(5),
                "no socket at {path:?}"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    fn send_raw(&mut self, bytes: &[u8]) -> Value {
        self.out.write_all(bytes).unwrap();
        let mut line = String::new();
        self.replies.read_line(&mut line).unwrap();
        assert!(line.ends_with('\n'), "one reply per line: {line:?}");
        serde_json::from_str(&line).unwrap_or_else(|e| panic!("{e}: {line}"))
    }

    pub(crate) fn send(&mut self, json: &str) -> Value {
        self.send_raw(format!("{json}\n").as_bytes())
    }

    /// The daemon's time t of its latest tick (from `stats`).
    pub(crate) fn now(&mut self) -> f64 {
        let r = self.send(r#"{"cmd":"stats"}"#);
        assert_eq!(r["ok"], true, "{r}");
        r["stats"]["t_s"].as_f64().unwrap()
    }
}

/// The record: header and rows.
pub(crate) fn record(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The set points the record shows in turn, each with the time it began.
pub(crate) fn reference_changes(path: &Path) -> Vec<(f64, [f64; 2])> {
    let (header, rows) = record(path);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (t, rx, ry) = (col("t"), col("r_x"), col("r_y"));
    let mut changes: Vec<(f64, [f64; 2])> = Vec::new();
    for row in &rows {
        let r = [row[rx], row[ry]];
        if changes.last().is_none_or(|c| c.1 != r) {
            changes.push((row[t], r));
        }
    }
    changes
}

/// True when `t` is an interval boundary t_k = k·h.
pub(crate) fn on_boundary(t: f64) -> bool {
    ((t / H) - (t / H).round()).abs() < 1e-6
}

#[test]
fn setpoint_moves_the_reference_at_the_next_boundary_and_bad_commands_change_nothing() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("ctl-setpoint");
    let rec = dir.join("rec.csv");
    let mut child = spawn(&config, 10.0, Some(&rec));
    let mut c = Client::connect(&socket);
    let mode = std::fs::metadata(&socket).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o660, "socket mode {mode:o}");
    std::thread::sleep(Duration::from_millis(1500));
    // Refused, each with one line naming what is wrong.
    for (bad, says) in [
        (r#"{"cmd":"setpoint","point":[20000,0]}"#, "point"),
        (r#"{"cmd":"setpoint","point":[1]}"#, "bad command"),
        (
            r#"{"cmd":"setpoint","point":[1,2],"speed":1}"#,
            "unknown field",
        ),
        ("setpoint 1 2", "bad command"),
        (
            r#"{"cmd":"waypoints","waypoints":[],"dwell":1}"#,
            "waypoints",
        ),
        (
            r#"{"cmd":"waypoints","waypoints":[[0,0]],"dwell":-1}"#,
            "dwell",
        ),
        (r#"{"cmd":"resume"}"#, "not paused"),
        (r#"{"cmd":"fly"}"#, "unknown variant"),
    ] {
        let r = c.send(bad);
        assert_eq!(r["ok"], false, "{bad}: {r}");
        let e = r["error"].as_str().unwrap();
        assert!(e.contains(says) && !e.contains('\n'), "{bad}: {e}");
    }
    // Bytes that are not UTF-8, and a line over 64 KiB: an error, then the
    // connection is closed; a new one works.
    let r = Client::connect(&socket).send_raw(b"\xff\xfe{}\n");
    assert!(r["error"].as_str().unwrap().contains("UTF-8"), "{r}");
    let mut long = Client::connect(&socket);
    let r = long.send_raw(&vec![b' '; 70_000]);
    assert!(r["error"].as_str().unwrap().contains("longer than"), "{r}");
    // `stats` has the fields of the log's summary.
    let stats = c.send(r#"{"cmd":"stats"}"#);
    let stat_keys: Vec<String> = stats["stats"]
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect();
    // The set point, from the tick count just before it is sent.
    let sent = c.now();
    let r = c.send(r#"{"cmd":"setpoint","point":[1.0,-1.0]}"#);
    assert_eq!(r, serde_json::json!({"ok": true}));
    let status = wait_with_deadline(&mut child, 15.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    assert!(!socket.exists(), "the socket is removed at exit");

    let changes = reference_changes(&rec);
    assert_eq!(changes.len(), 2, "{changes:?}");
    assert_eq!(changes[0], (0.0, [0.5, 0.0]), "nothing changed before");
    let (t_new, r_new) = changes[1];
    assert_eq!(r_new, [1.0, -1.0]);
    // At a boundary, after the command, and the first one whose plan was
    // solved after it (the one being solved may have started before).
    assert!(on_boundary(t_new), "changed at t = {t_new}");
    assert!(
        t_new > sent && t_new <= sent + 2.0 * H + STATS_LAG,
        "sent at {sent} s, changed at {t_new} s"
    );
    eprintln!("setpoint sent at t = {sent:.3} s, followed from t = {t_new:.3} s");
    // The robot got there: the output point within 5 cm at the end.
    let (header, rows) = record(&rec);
    let last = rows.last().unwrap();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let miss = (last[col("x1")] - 1.0).hypot(last[col("x3")] + 1.0);
    assert!(miss < 0.05, "{miss} m from the set point at the end");

    let summary = final_summary(&stderr);
    let mut log_keys: Vec<String> = summary
        .as_object()
        .unwrap()
        .keys()
        .filter(|k| !["timestamp", "level", "message", "target", "kind"].contains(&k.as_str()))
        .cloned()
        .collect();
    log_keys.sort();
    let mut stat_keys = stat_keys;
    stat_keys.sort();
    assert_eq!(stat_keys, log_keys);
    assert_eq!(summary["safety_trips"], 0, "{summary}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn commands_at_full_speed_for_five_seconds_leave_the_fast_loop_alone() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("ctl-flood");
    let mut child = spawn(&config, 8.0, None);
    let mut c = Client::connect(&socket);
    std::thread::sleep(Duration::from_millis(1500));
    let (mut done, mut busy, mut stats_sent, mut stats_done) = (0, 0, 0, 0);
    let started = Instant::now();
    // Each set point and schedule is tried in full before it is answered
    // (tens of milliseconds on this config), so the flood is a time, not a
    // count: five seconds of the daemon's eight.
    let mut i = 0;
    while started.elapsed() < Duration::from_secs(5) {
        let cmd = match i % 4 {
            0 => r#"{"cmd":"setpoint","point":[1.0,0.5]}"#,
            1 => r#"{"cmd":"stats"}"#,
            2 => r#"{"cmd":"setpoint","point":[0.5,0.0]}"#,
            _ => r#"{"cmd":"waypoints","waypoints":[[0.5,0.0],[1.0,0.5]],"dwell":2.0}"#,
        };
        let is_stats = i % 4 == 1;
        i += 1;
        stats_sent += usize::from(is_stats);
        let r = c.send(cmd);
        if r["ok"] == true {
            done += 1;
            stats_done += usize::from(is_stats);
        } else {
            // The optimizer's queue holds 64 changes between boundaries.
            let e = r["error"].as_str().unwrap();
            assert!(e.starts_with("busy"), "{cmd}: {e}");
            busy += 1;
        }
    }
    let took = started.elapsed().as_secs_f64();
    eprintln!("{i} commands in {took:.3} s: {done} done ({stats_done} stats), {busy} busy");
    // Every stats was answered, and the set points and schedules were tried
    // and taken one after another all along.
    assert_eq!(stats_done, stats_sent, "{i} sent");
    assert!(done - stats_done >= 15, "{done} done of {i}");
    let status = wait_with_deadline(&mut child, 15.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    let s = final_summary(&stderr);
    let exec_p99 = s["loop_exec_p99_us"].as_f64().unwrap();
    assert_run!(s, exec_p99 <= 10.0, "tick exec p99 {exec_p99} µs");
    assert_run!(s, s["deadline_misses"] == 0);
    // (Periods skipped on a late wake-up happen here without commands too:
    // the wake-up tail is scripts/soak.sh's business.)
    assert_run!(s, s["safety_trips"] == 0);
    assert_run!(s, s["non_finite_inputs"] == 0);
    let _ = std::fs::remove_dir_all(dir);
}
