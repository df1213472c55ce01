//! A commanded reference is tried before it is accepted: the optimizer
//! solves the plan for the next boundary with it, from the robot's predicted
//! state, and a set point it cannot plan for is refused with the reason and
//! the reference in force stays (a reload moving the waypoints too). An
//! accepted one is followed from the next boundary at which a plan solved
//! with it can be ready: the pending request is solved again when a command
//! comes between two.

use crate::common::*;
use crate::daemon::RT_LOCK;
use crate::lifecycle::{final_summary, wait_with_deadline};
use crate::run_assert::assert_run;
use crate::service::{
    Client, H, STATS_LAG, on_boundary, record, reference_changes, setup, spawn, stderr_of,
};
use std::net::UdpSocket;
use std::path::Path;
use std::time::Duration;

/// The first interval boundary after `t`.
fn next_boundary(t: f64) -> f64 {
    ((t / H).floor() + 1.0) * H
}

/// config/external.toml on a free port with a control socket at `socket`,
/// its waypoints replaced by `waypoints`.
fn external_text(port: u16, socket: &Path, waypoints: &str) -> String {
    let text = std::fs::read_to_string(repo_file("config/external.toml")).unwrap();
    let old = "waypoints = [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]]";
    assert!(text.contains(old));
    let text = text
        .replace("127.0.0.1:7600", &format!("127.0.0.1:{port}"))
        .replace(old, &format!("waypoints = {waypoints}"));
    format!(
        "{text}\n[service]\ncontrol_socket = \"{}\"\n",
        socket.display()
    )
}

/// How long before a boundary a new reference still gets a second solve
/// for it: the optimizer's 20 ms guard and three solves of about 10 ms at
/// the most here.
const SECOND_SOLVE_GUARD: f64 = 0.05;

/// config/external.toml, its robot in another process (`rhcd plant`): the
/// unicycle planned with its heading, whose exact-Hessian solve from where
/// the robot is has no strict minimum for a set point kilometres away.
#[test]
fn a_set_point_the_optimizer_cannot_plan_for_is_refused_and_the_reference_stays() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, _) = setup("trial");
    let port = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let config = dir.join("external.toml");
    let schedule = "[[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]]";
    std::fs::write(&config, external_text(port, &socket, schedule)).unwrap();
    let (c_path, rec) = (config.to_str().unwrap(), dir.join("rec.csv"));
    let r_path = rec.to_str().unwrap();
    let daemon = [
        "run",
        "--config",
        c_path,
        "--duration",
        "9",
        "--record",
        r_path,
    ];
    let mut child = spawn_rhcd(&[&daemon[..], &["--log-format", "json"]].concat());
    std::thread::sleep(Duration::from_millis(300));
    let mut robot = spawn_rhcd(&["plant", "--config", c_path, "--duration", "11"]);
    // Connected once the robot runs: the connections served while the
    // daemon waits for it end with the wait.
    std::thread::sleep(Duration::from_millis(3000));
    let mut c = Client::connect(&socket);
    // Inside the envelope (10 000 less its margin), but 5 km away.
    let r = c.send(r#"{"cmd":"setpoint","point":[5000.0,0.0]}"#);
    assert_eq!(r["ok"], false, "{r}");
    let e = r["error"].as_str().unwrap();
    // Refused by the trial solve, or, where its cold solve got further in
    // its time (a quieter machine), by the closed loop its plan predicts,
    // which leaves the envelope: either way one line, and nothing changes.
    let why = |e: &str| e.contains("trial solve") || e.contains("the predicted closed loop");
    assert!(
        why(e) && e.contains("reference in force stays") && !e.contains('\n'),
        "{e}"
    );
    // The same point among the waypoints of a reloaded file: the whole file refused.
    let far = "[[5000.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]]";
    std::fs::write(&config, external_text(port, &socket, far)).unwrap();
    let r = c.send(r#"{"cmd":"reload"}"#);
    assert_eq!(r["ok"], false, "{r}");
    let e = r["error"].as_str().unwrap();
    assert!(e.starts_with("reload refused") && why(e), "{e}");
    // A point within reach is accepted.
    let sent = c.now();
    let r = c.send(r#"{"cmd":"setpoint","point":[1.0,-1.0]}"#);
    assert_eq!(r, serde_json::json!({"ok": true}));
    // Accepted once its tryout is done (a cold solve and the closed loop
    // it predicts, some 0.1 s here): the boundaries count from then.
    let accepted = c.now();
    let status = wait_with_deadline(&mut child, 15.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    let _ = wait_with_deadline(&mut robot, 5.0);
    let changes = reference_changes(&rec);
    assert!(changes.iter().all(|(_, r)| r[0] < 10.0), "{changes:?}");
    let (t_new, r_new) = *changes.last().unwrap();
    assert_eq!(r_new, [1.0, -1.0], "{changes:?}");
    // From the next boundary, or from the one after when the command came
    // too close before it for a second solve (20 ms and three solve times,
    // docs/design.md, "A command between two requests"; the run's start
    // and so its boundaries fall anywhere in the test's own time).
    let next = (accepted / H).ceil() * H;
    let due = if next - accepted > SECOND_SOLVE_GUARD {
        next
    } else {
        next + H
    };
    assert!(
        t_new > sent && t_new <= due + STATS_LAG,
        "sent at {sent}, followed from {t_new}"
    );
    let s = final_summary(&stderr);
    // The refused trials cost the control path nothing.
    assert_run!(s, s["fallbacks"] == 0);
    assert_run!(s, s["safety_trips"] == 0);
    assert_eq!(
        (s["r_x"].as_f64(), s["r_y"].as_f64()),
        (Some(1.0), Some(-1.0))
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_set_point_sent_mid_interval_is_followed_from_the_next_boundary() {
    let _guard = RT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, socket, config) = setup("trial-latency");
    let rec = dir.join("rec.csv");
    let mut child = spawn(&config, 10.0, Some(&rec));
    let mut c = Client::connect(&socket);
    std::thread::sleep(Duration::from_millis(1500));
    let points = [[1.0, 1.0], [0.5, 1.5]];
    let mut sent = Vec::new();
    while sent.len() < 8 {
        // Between 50 and 300 ms into an interval: the plan for the next
        // boundary has been published, and there is time to solve it again.
        let t = c.now();
        let into = t - (t / H).floor() * H;
        if !(0.05..0.3).contains(&into) {
            std::thread::sleep(Duration::from_millis(10));
            continue;
        }
        let point = points[sent.len() % 2];
        let r = c.send(&format!(
            r#"{{"cmd":"setpoint","point":[{},{}]}}"#,
            point[0], point[1]
        ));
        assert_eq!(r["ok"], true, "{r}");
        sent.push((t, point));
        std::thread::sleep(Duration::from_millis(700));
    }
    let status = wait_with_deadline(&mut child, 15.0).expect("ran its duration");
    let stderr = stderr_of(&mut child);
    assert_eq!(status.code(), Some(0), "{stderr}");
    let s = final_summary(&stderr);
    // A trip holds plans back: the record would then say nothing of the commands.
    assert_run!(s, s["safety_trips"] == 0);
    let changes = reference_changes(&rec);
    let (header, rows) = record(&rec);
    let t_col = header.iter().position(|h| h == "t").unwrap();
    let times: Vec<f64> = rows.iter().map(|r| r[t_col]).collect();
    assert_eq!(changes.len(), sent.len() + 1, "{changes:?} for {sent:?}");
    let mut delays = Vec::new();
    let mut next = 0;
    for ((t_new, r), (t_sent, point)) in changes[1..].iter().zip(&sent) {
        assert_eq!(*r, *point);
        // At a boundary, or at the first tick the fast loop ran after it
        // (a loaded machine can make it skip ticks, never burst them).
        let b = (t_new / H).floor() * H;
        let ran_between = times.iter().any(|&t| t >= b - 1e-9 && t < t_new - 1e-9);
        assert!(on_boundary(*t_new) || !ran_between, "changed at {t_new}");
        assert!(*t_new > *t_sent && *t_new <= t_sent + 2.0 * H + STATS_LAG);
        // `stats`'s t lags the fast loop by about STATS_LAG, which cannot
        // cross a boundary 200 ms away; a second solve can still be left
        // out when the machine is loaded (three solve times and 20 ms must
        // fit), and the command then goes with the next request.
        next += usize::from((t_new - next_boundary(*t_sent)).abs() < 1e-6);
        delays.push(t_new - t_sent);
    }
    eprintln!("set point to boundary: {delays:.3?} s");
    assert!(
        next >= sent.len() - 2,
        "{next} of {} at the next boundary: {delays:?}",
        sent.len()
    );
    delays.sort_by(f64::total_cmp);
    assert!(delays[delays.len() / 2] < H, "median {delays:?}");
    assert_run!(s, s["deadline_misses"] == 0);
    assert_run!(s, s["late_adoptions"] == 0);
    assert_run!(s, s["solver_failures"] == 0);
    let _ = std::fs::remove_dir_all(dir);
}
